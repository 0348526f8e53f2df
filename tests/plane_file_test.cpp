// Plane files: the thesis's example (Figure 14) reads and writes byte for
// byte; every malformed case names the file and line.
#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <utility>

#include "geometry/plane_file.h"
#include "test_support.h"

namespace stfx {
namespace {

const char* kThesisExample =
    "num_planes 3\n"
    "start_plane 0\n"
    "normal 0 0 1\n"
    "origin -0.5 -0.5 0\n"
    "point1 1 0 0\n"
    "point2 0 1 0\n"
    "end_plane 0\n"
    "start_plane 1\n"
    "normal 0 0 1\n"
    "origin -0.5 -0.5 50\n"
    "point1 1 0 0\n"
    "point2 0 1 0\n"
    "end_plane 1\n"
    "start_plane 2\n"
    "normal 0 0 1\n"
    "origin -0.5 -0.5 100\n"
    "point1 1 0 0\n"
    "point2 0 1 0\n"
    "end_plane 2\n";

TEST(PlaneFile, ReadsTheThesisExample) {
  auto planes = parse_plane_file(kThesisExample, "thesis.plane");
  ASSERT_TRUE(planes) << planes.error().message;
  ASSERT_EQ(planes->size(), 3u);
  EXPECT_EQ((*planes)[1].origin, glm::dvec3(-0.5, -0.5, 50));
  EXPECT_EQ((*planes)[2].origin, glm::dvec3(-0.5, -0.5, 100));
  EXPECT_EQ((*planes)[0].u, glm::dvec3(1, 0, 0));
  EXPECT_EQ((*planes)[0].v, glm::dvec3(0, 1, 0));
  EXPECT_EQ((*planes)[0].normal, glm::dvec3(0, 0, 1));
}

TEST(PlaneFile, WritesTheThesisExampleByteForByte) {
  auto planes = parse_plane_file(kThesisExample, "thesis.plane");
  ASSERT_TRUE(planes);
  EXPECT_EQ(format_plane_file(*planes), kThesisExample);
}

TEST(PlaneFile, ShippedThesisExampleMatchesFigure14) {
  EXPECT_EQ(test::read_file(test::source_path("config/effects/thesis-example.plane")), kThesisExample);
}

TEST(PlaneFile, RoundTripsArbitraryNumbersExactly) {
  Plane p = plane_from_axes({0.1, -1e-7, 123456.789}, {1.0 / 3.0, 0, 0.25}, {0, 2.5, -0.125});
  auto again = parse_plane_file(format_plane_file({p, p}), "x");
  ASSERT_TRUE(again);
  EXPECT_EQ((*again)[0], p);
  EXPECT_EQ((*again)[1], p);
}

TEST(PlaneFile, AcceptsCommentsBlankLinesAndAnyFieldOrder) {
  auto planes = parse_plane_file(
      "# my effect\nnum_planes 1\n\nstart_plane 7\npoint2 0 1 0\norigin 1 2 3\r\n"
      "point1 1 0 0\nnormal 0 0 1 # forward\nend_plane 7\n",
      "f");
  ASSERT_TRUE(planes) << planes.error().message;
  EXPECT_EQ((*planes)[0].origin, glm::dvec3(1, 2, 3));
}

struct BadCase {
  const char* text;
  const char* expected;  // substring of the message
};

void PrintTo(const BadCase& c, std::ostream* os) {
  *os << c.expected;
}

class MalformedPlaneFile : public ::testing::TestWithParam<BadCase> {};

TEST_P(MalformedPlaneFile, IsRejectedWithFileAndLine) {
  auto planes = parse_plane_file(GetParam().text, "bad.plane");
  ASSERT_FALSE(planes);
  EXPECT_EQ(planes.error().kind, ErrorKind::BadInput);
  EXPECT_NE(planes.error().message.find(GetParam().expected), std::string::npos) << planes.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MalformedPlaneFile,
    ::testing::Values(
        BadCase{"", "bad.plane:1: not a plane file"},
        BadCase{"num_planes 1\nstart_plane 0\nnormal 0 0 1\norigin 0 0 0\npoint1 1 0 0\nend_plane 0\n",
                "bad.plane:6: plane 0 (from line 2) has no 'point2'"},
        BadCase{"num_planes 1\nstart_plane 0\nnormal 0 0 1\norigin 0 x 0\n",
                "bad.plane:4: 'x' in 'origin' is not a finite number"},
        BadCase{"num_planes 1\nstart_plane 0\nnormal 0 0 nan\n",
                "bad.plane:3: 'nan' in 'normal' is not a finite number"},
        BadCase{"num_planes 1\nstart_plane 0\nnormal 0 0 1\norigin 0 0\n", "bad.plane:4: 'origin' takes three numbers"},
        BadCase{"num_planes 2\nstart_plane 0\nnormal 0 0 1\norigin 0 0 0\npoint1 1 0 0\npoint2 0 1 0\nend_plane 0\n",
                "num_planes says 2 but the file has 1"},
        BadCase{"num_planes 1\nstart_plane 0\nnormal 0 0 1\norigin 0 0 0\npoint1 1 0 0\npoint2 0 1 0\nend_plane 1\n",
                "bad.plane:7: 'end_plane 1' closes plane 0"},
        BadCase{"num_planes 1\nstart_plane 0\nnormal 0 0 1\norigin 0 0 0\npoint1 1 0 0\npoint2 0 1 0\n",
                "has no end_plane"},
        BadCase{"num_planes one\n", "bad.plane:1: 'one' is not a plane count"},
        BadCase{"num_planes 1\nbogus 1 2 3\n", "bad.plane:2: unknown keyword 'bogus'"},
        BadCase{"num_planes 1\nstart_plane 0\nnormal 0 0 0\norigin 0 0 0\npoint1 1 0 0\npoint2 0 1 0\nend_plane 0\n",
                "bad.plane:7: plane 0 has a zero normal"},
        BadCase{"num_planes 1\nstart_plane 0\nnormal 0 0 1\nnormal 0 0 1\n",
                "bad.plane:4: plane 0 has two 'normal' lines"},
        BadCase{"start_plane 0\n", "bad.plane:1: expected 'num_planes N'"},
        BadCase{"num_planes 1\nstart_plane 0\nnormal 0 0 1\norigin 0 0 0\npoint1 1 0 0.5\npoint2 2 0 1\nend_plane 0\n",
                "bad.plane:7: plane 0 has parallel point1 and point2"},
        BadCase{"num_planes 1\nslices 0\n", "bad.plane:2: 'slices' takes the number of output frames"},
        BadCase{"num_planes 1\nslices 3\nslices 4\n", "bad.plane:3: second 'slices'"},
        BadCase{"num_planes 1\nmode sideways\n", "bad.plane:2: 'mode' takes one of explicit, parallel, interpolate"},
        BadCase{"num_planes 1\nstart_plane 0\nslices 3\n", "bad.plane:3: 'slices' inside plane 0"}));

// stfx's optional lines: how many frames a preset makes, and how. Files
// without them are thesis files as before; the planes are the same either way.
TEST(PlaneFile, CarriesItsSliceCountAndMode) {
  const std::string body = "start_plane 0\nnormal 0 0 1\norigin -0.5 -0.5 0\npoint1 1 0 0\npoint2 0 1 0\nend_plane 0\n";
  auto with = parse_plane_file_with_settings("num_planes 1\nslices 51\nmode parallel\n" + body, "p.plane");
  ASSERT_TRUE(with) << with.error().message;
  EXPECT_EQ(with->slices, 51);
  EXPECT_EQ(with->mode, "parallel");
  auto without = parse_plane_file_with_settings("num_planes 1\n" + body, "p.plane");
  ASSERT_TRUE(without);
  EXPECT_FALSE(without->slices);
  EXPECT_TRUE(without->mode.empty());
  ASSERT_EQ(with->planes.size(), 1U);
  EXPECT_EQ(with->planes[0].origin, without->planes[0].origin);
}

// Every shipped preset runs alone: the frames it makes are its 'slices'.
TEST(PlaneFile, ShippedPresetsRunAloneWithTheirSliceCount) {
  test::ScratchDir dir;
  for (const auto& [name, slices] :
       {std::pair{"slow-x4", 161}, std::pair{"standstill", 120}, std::pair{"swapping-direction", 51}}) {
    const std::string preset = test::source_path("config/effects/" + std::string(name) + ".plane");
    auto file = read_plane_file_with_settings(preset);
    ASSERT_TRUE(file) << file.error().message;
    EXPECT_EQ(file->slices, slices) << name;
    const auto result = test::run_stfx("render " + test::source_path("tests/data/media/car-detection.mp4") +
                                       " --frames 40:200 --scale 16 --interp nearest --planes " + preset + " -o " +
                                       dir.file(std::string(name) + ".raw"));
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("wrote " + std::to_string(slices) + " frames"), std::string::npos) << result.output;
  }
}

}  // namespace
}  // namespace stfx
