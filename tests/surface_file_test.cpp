// Surface files: every kind read, written back and read again to the same
// surfaces; every problem one line naming FILE:LINE:COLUMN; and `stfx render
// --surfaces` end to end (a plane as a surface file gives --planes' bytes).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "geometry/plane_file.h"
#include "geometry/surface_file.h"
#include "test_support.h"

namespace stfx {
namespace {

Result<SurfaceFile> parse(const std::string& text, test::ScratchDir& dir) {
  MemoryBudget budget(std::uint64_t{1} << 30);
  return parse_surface_file(text, dir.file("s.toml"), budget);
}

std::string error_of(const std::string& text) {
  test::ScratchDir dir;
  auto file = parse(text, dir);
  if (file) return "(no error)";
  // Names relative to the scratch folder, for readable expectations.
  std::string message = file.error().message;
  const std::string prefix = dir.file("");
  if (message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
  return message;
}

constexpr const char* kEveryKind = R"(slices = 12
between = "warp"
[[surface]]
kind = "plane"
origin = [-0.5, -0.5, 3]
u = [1, 0, 0.1]
v = [0, 1, 0]
[[surface]]
kind = "heightfield"
expression = "10 + 20 * sin(2 * pi * u) * v"
t_black = 1
t_white = 2.5
[[surface]]
kind = "quadric"
coefficients = [0.5, 1, 0.2, 0, 0.1, 0, 0, 0.2, 0, 0]
value = 0.25
root = "high"
space = "unit"
[[surface]]
kind = "bezier"
size = [2, 3]
points = [[0, 0, 1], [10, 0, 2], [0, 5, 3], [10, 5, 4], [0, 10, 5], [10, 10, 6]]
[[surface]]
kind = "nurbs"
size = [4, 2]
degree = [2, 1]
weights = [1, 2, 1, 1, 1, 1, 3, 1]
knots_u = [0, 0, 0, 2, 4, 4, 4]
points = [[0, 0, 1], [3, 0, 2], [6, 0, 3], [9, 0, 4], [0, 9, 5], [3, 9, 6], [6, 9, 7], [9, 9, 8]]
)";

TEST(SurfaceFile, ReadsEveryKindAndWritesItBackExactly) {
  test::ScratchDir dir;
  auto file = parse(kEveryKind, dir);
  ASSERT_TRUE(file) << file.error().message;
  ASSERT_EQ(file->surfaces.size(), 5U);
  EXPECT_EQ(file->slices, 12);
  EXPECT_EQ(file->between, Between::Warp);
  EXPECT_EQ(file->surfaces[0].plane.u, glm::dvec3(1, 0, 0.1));
  EXPECT_EQ(file->surfaces[2].quadric.root, QuadricRoot::High);
  EXPECT_EQ(file->surfaces[3].spline.degree_u, 1);
  EXPECT_EQ(file->surfaces[3].spline.degree_v, 2);
  // Knots rescaled to the [0, 1] domain.
  EXPECT_EQ(file->surfaces[4].spline.knots_u, (std::vector<double>{0, 0, 0, 0.5, 1, 1, 1}));

  const std::string written = format_surface_file(*file);
  auto again = parse(written, dir);
  ASSERT_TRUE(again) << again.error().message << "\n" << written;
  EXPECT_EQ(format_surface_file(*again), written);
  const VolumeExtent extent{10, 10, 10};
  for (std::size_t k = 0; k < file->surfaces.size(); ++k) {
    for (const auto& [u, v] : {std::pair{0.1, 0.7}, {0.5, 0.5}, {0.99, 0.02}}) {
      const auto a = evaluate(file->surfaces[k], extent, u, v);
      const auto b = evaluate(again->surfaces[k], extent, u, v);
      ASSERT_EQ(a.has_value(), b.has_value()) << k;
      if (a) {
        EXPECT_EQ(*a, *b) << k;
      }
    }
  }
}

TEST(SurfaceFile, MapsAndMeshesAreReadBesideTheFile) {
  test::ScratchDir dir;
  std::ofstream(dir.file("ramp.pgm"), std::ios::binary) << "P5\n2 1\n255\n" << '\0' << '\xff';
  std::ofstream(dir.file("sheet.obj")) << "v 0 0 1\nv 9 0 2\nv 0 9 3\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";
  auto file = parse(R"(between = "explicit"
[[surface]]
kind = "heightfield"
map = "ramp.pgm"
t_black = 10
t_white = 20
[[surface]]
kind = "mesh"
file = "sheet.obj"
)",
                    dir);
  ASSERT_TRUE(file) << file.error().message;
  const VolumeExtent extent{10, 10, 10};
  // The map's pixel centres are u = 0.25 (black) and 0.75 (white).
  EXPECT_DOUBLE_EQ(evaluate(file->surfaces[0], extent, 0.25, 0.5)->z, 10.0);
  EXPECT_DOUBLE_EQ(evaluate(file->surfaces[0], extent, 0.5, 0.5)->z, 15.0);
  EXPECT_DOUBLE_EQ(evaluate(file->surfaces[0], extent, 0.9, 0.5)->z, 20.0);
  EXPECT_EQ(file->surfaces[1].mesh.triangles.size(), 1U);
  const auto inside = evaluate(file->surfaces[1], extent, 0.25, 0.25);
  ASSERT_TRUE(inside);
  EXPECT_NEAR(inside->z, 1.0 + 0.25 + 0.5, 1e-6);
  EXPECT_FALSE(evaluate(file->surfaces[1], extent, 0.75, 0.75)) << "outside the triangle";
}

TEST(SurfaceFile, PlyMeshesAndMeshesWithoutTextureCoordinates) {
  test::ScratchDir dir;
  // The same triangle as an ASCII PLY, (u, v) as its vertices' s and t.
  std::ofstream(dir.file("sheet.ply"))
      << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nproperty float s\nproperty float t\nelement face 1\n"
         "property list uchar int vertex_indices\nend_header\n"
         "0 0 1 0 0\n9 0 2 1 0\n0 9 3 0 1\n3 0 1 2\n";
  std::ofstream(dir.file("bare.obj")) << "v 0 0 1\nv 9 0 2\nv 0 9 3\nf 1 2 3\n";
  auto file = parse("between = \"explicit\"\n[[surface]]\nkind = \"mesh\"\nfile = \"sheet.ply\"\n", dir);
  ASSERT_TRUE(file) << file.error().message;
  const auto inside = evaluate(file->surfaces[0], {10, 10, 10}, 0.25, 0.25);
  ASSERT_TRUE(inside);
  EXPECT_NEAR(inside->z, 1.75, 1e-6);
  EXPECT_NEAR(inside->x, 2.25, 1e-6);
  auto bare = parse("between = \"explicit\"\n[[surface]]\nkind = \"mesh\"\nfile = \"bare.obj\"\n", dir);
  ASSERT_FALSE(bare);
  EXPECT_NE(bare.error().message.find("s.toml:4:8: surface[0].file: "), std::string::npos) << bare.error().message;
  EXPECT_NE(bare.error().message.find("has no texture coordinates"), std::string::npos) << bare.error().message;
}

TEST(SurfaceFile, EveryProblemNamesFileLineAndColumn) {
  const std::string head = "between = \"explicit\"\n[[surface]]\n";
  EXPECT_EQ(error_of(head + "kind = \"sphere\"\n"),
            "s.toml:3:8: surface[0].kind: \"sphere\" is not a choice (expected plane, heightfield, quadric, bezier, "
            "nurbs or mesh)");
  EXPECT_EQ(error_of(head + "kind = \"plane\"\norigin = [0, 0]\nu = [1, 0, 0]\nv = [0, 1, 0]\n"),
            "s.toml:4:10: surface[0].origin: got 2 numbers (expected [x, y, t])");
  EXPECT_EQ(error_of(head + "kind = \"bezier\"\nsize = [2, 2]\npoints = [[0, 0, 0]]\n"),
            "s.toml:5:10: surface[0].points: got 1 points (expected m x n = 4, row by row)");
  // The column of the expression's fault: at its end, the closing quote.
  EXPECT_EQ(error_of(head + "kind = \"heightfield\"\nexpression = \"1 + 2 *\"\nt_black = 0\nt_white = 1\n"),
            "s.toml:4:22: surface[0].expression: Unexpected end of expression at position 8 (in \"1 + 2 *\")");
  // An unknown name: its own column.
  EXPECT_EQ(
      error_of(head + "kind = \"heightfield\"\nexpression = \"1 + w * 2\"\nt_black = 0\nt_white = 1\n").substr(0, 39),
      "s.toml:4:19: surface[0].expression: Une");
  EXPECT_EQ(error_of(head + "kind = \"heightfield\"\nmap = \"none.png\"\nt_black = 0\nt_white = 1\n").substr(0, 41),
            "s.toml:4:7: surface[0].map: no such file:");
  EXPECT_EQ(error_of(head + "kind = \"nurbs\"\nsize = [3, 2]\nknots_u = [0, 0, 1, 0.5, 1, 1]\n"
                            "points = [[0,0,0],[1,0,0],[2,0,0],[0,1,0],[1,1,0],[2,1,0]]\n"),
            "s.toml:5:11: surface[0].knots_u: knot 3 is less than the one before (expected non-decreasing knots)");
  EXPECT_EQ(error_of(head + "kind = \"quadric\"\ncoefficients = [1, 1, 0, 0, 0, 0, 0, 0, 0, 1]\n"),
            "s.toml:4:16: surface[0].coefficients: F does not depend on t (expected a2, a4, a5 or a8 not 0)");
  EXPECT_EQ(error_of(head + "kind = \"plane\"\ncolour = 3\n"),
            "s.toml:4:1: surface[0].colour: unknown key (expected one of kind, origin, u, v or normal)");
  EXPECT_EQ(error_of("between = \"warp\"\n[[surface]]\nkind = \"plane\"\norigin = [0, 0, 0]\nu = [1, 0, 0]\n"
                     "v = [0, 1, 0]\n"),
            "s.toml:1:1: surface: between = \"warp\" needs a front and a back surface (got one)");
  EXPECT_EQ(error_of("slices = 3\n[surface\n").substr(0, 12), "s.toml:2:9: ");
  EXPECT_EQ(error_of("slices = 0\n"), "s.toml:1:10: slices: 0 is out of range (expected 1..1000000)");
}

// `stfx render --surfaces` against `--planes`, and bad files through the CLI.
class SurfaceCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto made = test::run_command(std::string(STFX_FFMPEG) +
                                        " -loglevel error -f lavfi -i testsrc=size=96x64:rate=10 "
                                        "-frames:v 30 -pix_fmt yuv420p " +
                                        dir_.file("in.y4m"));
    ASSERT_EQ(made.exit_code, 0) << made.output;
  }
  test::ScratchDir dir_;
};

TEST_F(SurfaceCli, APlaneAsASurfaceFileGivesThePlaneFilesFrames) {
  const std::vector<Plane> planes = {plane_from_axes({-0.5, -0.5, 2}, {1, 0, 0.2}, {0, 1, 0.05}),
                                     plane_from_axes({-0.5, -0.5, 20}, {1, 0, -0.1}, {0, 1, 0})};
  ASSERT_TRUE(write_plane_file(dir_.file("p.planes"), planes, false));
  test::write_file(dir_.file("p.toml"), R"(slices = 9
between = "warp"
[[surface]]
kind = "bezier"
size = [2, 2]
points = [[-0.5, -0.5, 2], [95.5, -0.5, 21.2], [-0.5, 63.5, 5.2], [95.5, 63.5, 24.4]]
[[surface]]
kind = "plane"
origin = [-0.5, -0.5, 20]
u = [1, 0, -0.1]
v = [0, 1, 0]
)");
  const std::string in = dir_.file("in.y4m");
  auto a = test::run_stfx("render " + in + " --planes " + dir_.file("p.planes") +
                          " --slices 9 --mode interpolate --interp nearest -o " + dir_.file("a.y4m"));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  auto b = test::run_stfx("render " + in + " --surfaces " + dir_.file("p.toml") + " --interp nearest -o " +
                          dir_.file("b.y4m") + " --save-surfaces " + dir_.file("saved.toml"));
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_NE(b.output.find("wrote 9 frames"), std::string::npos) << b.output;
  EXPECT_EQ(test::read_file(dir_.file("a.y4m")), test::read_file(dir_.file("b.y4m")));
  // The saved file renders the same frames again.
  auto c = test::run_stfx("render " + in + " --surfaces " + dir_.file("saved.toml") + " --interp nearest -o " +
                          dir_.file("c.y4m"));
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_EQ(test::read_file(dir_.file("b.y4m")), test::read_file(dir_.file("c.y4m")));
}

TEST_F(SurfaceCli, EveryRendererRendersASurfaceFileAlike) {
  // A bent NURBS surface: software, volumepro and (where EGL works) gles give
  // the same frames with nearest.
  test::write_file(dir_.file("bent.toml"), R"(slices = 4
between = "warp"
[[surface]]
kind = "nurbs"
size = [4, 3]
degree = [3, 2]
points = [[-0.5, -0.5, 2], [31, 0, 20], [63, -1, 5], [95.5, -0.5, 12],
          [0, 31, 28], [31, 30, 3], [64, 32, 18], [95, 31, 29],
          [-0.5, 63.5, 4], [31, 64, 22], [63, 63, 9], [95.5, 63.5, 16]]
[[surface]]
kind = "quadric"
coefficients = [0.002, 0.003, 0, 0, 0, 0, -0.2, -0.2, -1, 25]
)");
  const std::string in = dir_.file("in.y4m");
  std::string reference;
  for (const std::string renderer : {"software", "volumepro", "gles"}) {
    const std::string out = dir_.file(renderer + ".y4m");
    auto run = test::run_stfx("render " + in + " --surfaces " + dir_.file("bent.toml") +
                              " --interp nearest --renderer " + renderer + " -o " + out);
    if (renderer == "gles" && run.exit_code != 0 && run.output.find("EGL") != std::string::npos) {
      std::printf("gles: not available here (%s)\n", run.output.c_str());
      continue;
    }
    ASSERT_EQ(run.exit_code, 0) << renderer << ": " << run.output;
    if (reference.empty()) {
      reference = test::read_file(out);
    } else {
      EXPECT_EQ(test::read_file(out), reference) << renderer;
    }
  }
}

TEST_F(SurfaceCli, BadSurfaceFilesAndMixedOptionsExitWithTwo) {
  test::write_file(dir_.file("bad.toml"), "between = \"explicit\"\n[[surface]]\nkind = \"bezier\"\nsize = [1, 2]\n");
  const std::string in = dir_.file("in.y4m");
  auto bad = test::run_stfx("render " + in + " --surfaces " + dir_.file("bad.toml") + " -o " + dir_.file("x.y4m"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("bad.toml:4:9: surface[0].size[0]: 1 is out of range (expected 2..16)"), std::string::npos)
      << bad.output;
  auto mixed = test::run_stfx("render " + in + " --surfaces " + dir_.file("bad.toml") + " --planes x.planes -o " +
                              dir_.file("x.y4m"));
  EXPECT_EQ(mixed.exit_code, 2);
  EXPECT_NE(mixed.output.find("--planes is for planes"), std::string::npos) << mixed.output;
  EXPECT_FALSE(std::filesystem::exists(dir_.file("x.y4m")));
}

}  // namespace
}  // namespace stfx
