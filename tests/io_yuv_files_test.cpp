// Headerless YUV: planar (.qcif, .yuv) and separated (.y .u .v) readers and
// writers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "frame_helpers.h"
#include "io/format.h"
#include "io/readers_writers.h"
#include "test_support.h"

namespace stfx {
namespace {

using test::ScratchDir;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

constexpr Size2 kQcif{176, 144};

std::string plane_bytes(const std::vector<Frame>& frames, std::size_t plane) {
  std::string out;
  for (const Frame& frame : frames) {
    const auto& pixels = frame.planes[plane].pixels;
    out.append(reinterpret_cast<const char*>(pixels.data()), pixels.size());
  }
  return out;
}

std::string interleaved_bytes(const std::vector<Frame>& frames) {
  std::string out;
  for (const Frame& frame : frames) {
    for (std::size_t p = 0; p < static_cast<std::size_t>(frame.format.plane_count()); ++p) {
      out.append(reinterpret_cast<const char*>(frame.planes[p].pixels.data()), frame.planes[p].pixels.size());
    }
  }
  return out;
}

using WriterFactory = Result<std::unique_ptr<FrameWriter>> (*)(const std::string&, const FrameFormat&,
                                                               const OutputOptions&);

void write_all(WriterFactory open, const std::string& path, const std::vector<Frame>& frames) {
  auto writer = open(path, frames.at(0).format, {});
  ASSERT_TRUE(writer) << writer.error().message;
  test::write_frames(**writer, frames);
}

std::vector<Frame> read_all_reusing_planes(FrameReader& reader) {
  std::vector<Frame> frames;
  Frame frame;
  frame.allocate(reader.info().format);
  const std::uint8_t* y = frame.planes[0].pixels.data();
  for (;;) {
    auto got = reader.read(frame);
    EXPECT_TRUE(got) << got.error().message;
    if (!got || !*got) break;
    EXPECT_EQ(frame.planes[0].pixels.data(), y) << "the reader reallocated the caller's plane";
    frames.push_back(frame);
  }
  return frames;
}

void expect_bad_input(const Result<std::unique_ptr<FrameReader>>& reader, const std::string& text) {
  ASSERT_FALSE(reader) << "opened; expected: " << text;
  EXPECT_EQ(reader.error().kind, ErrorKind::BadInput) << reader.error().message;
  EXPECT_THAT(reader.error().message, HasSubstr(text));
  EXPECT_EQ(reader.error().message.find('\n'), std::string::npos);
}

OutputOptions forced() {
  OutputOptions options;
  options.force = true;
  return options;
}

// ------------------------------------------------------------------ planar

TEST(PlanarYuv, RoundTripOddSize) {
  ScratchDir dir;
  const std::string path = dir.file("odd.yuv");
  const auto frames = test::pattern_frames({33, 17, ColourModel::Yuv420}, 3);
  write_all(io::open_planar_yuv_writer, path, frames);
  EXPECT_EQ(test::read_file(path), interleaved_bytes(frames));
  EXPECT_EQ(test::read_file(path).size(), 3U * (33 * 17 + 2 * 17 * 9));
  auto reader = io::open_planar_yuv_reader(path, {33, 17});
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().format, (FrameFormat{33, 17, ColourModel::Yuv420}));
  EXPECT_EQ((*reader)->info().frame_count, 3U);
  EXPECT_DOUBLE_EQ((*reader)->info().fps, 25.0);
  EXPECT_EQ((*reader)->info().description, "planar YUV 4:2:0 33x17, 25 fps assumed");
  test::expect_same_frames(read_all_reusing_planes(**reader), frames);
}

TEST(PlanarYuv, ReadsQcif) {
  ScratchDir dir;
  const std::string path = dir.file("clip.qcif");
  const auto frames = test::pattern_frames({176, 144, ColourModel::Yuv420}, 2);
  test::write_file(path, interleaved_bytes(frames));
  auto reader = open_reader(path, {});  // QCIF size from the dispatcher
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().description, "planar YUV 4:2:0 176x144 (QCIF), 25 fps assumed");
  EXPECT_EQ((*reader)->info().frame_count, 2U);
  test::expect_same_frames(read_all_reusing_planes(**reader), frames);
  auto skipper = io::open_planar_yuv_reader(path, kQcif);
  ASSERT_TRUE(skipper);
  ASSERT_TRUE((*skipper)->skip(1));
  test::expect_same_frames(read_all_reusing_planes(**skipper), {frames[1]});
}

TEST(PlanarYuv, RejectsPartialFramesEmptyAndMissingFiles) {
  ScratchDir dir;
  const std::string path = dir.file("clip.qcif");
  test::write_file(path, std::string(40000, 'x'));
  expect_bad_input(io::open_planar_yuv_reader(path, kQcif),
                   path + ": 40000 bytes is not a whole number of 176x144 4:2:0 frames (38016 bytes each)");
  test::write_file(path, "");
  expect_bad_input(io::open_planar_yuv_reader(path, kQcif), path + ": empty file (no frames)");
  expect_bad_input(io::open_planar_yuv_reader(dir.file("none.yuv"), kQcif), dir.file("none.yuv") + ": no such file");
  expect_bad_input(io::open_planar_yuv_reader(path, {999999999, 2}), path + ": frame size 999999999x2");
  expect_bad_input(io::open_planar_yuv_reader(path, {0, 2}), path + ": frame size 0x2");
}

TEST(PlanarYuv, WriterRefusesOtherModelsAndExistingFiles) {
  ScratchDir dir;
  const std::string path = dir.file("out.yuv");
  auto grey = io::open_planar_yuv_writer(path, {8, 8, ColourModel::Grey}, {});
  ASSERT_FALSE(grey);
  EXPECT_THAT(grey.error().message, HasSubstr(path));
  test::write_file(path, "keep");
  auto writer = io::open_planar_yuv_writer(path, {8, 8, ColourModel::Yuv420}, {});
  ASSERT_FALSE(writer);
  EXPECT_THAT(writer.error().message, HasSubstr(path + ": exists"));
  EXPECT_EQ(test::read_file(path), "keep");
  write_all([](const std::string& p, const FrameFormat& f,
               const OutputOptions&) { return io::open_planar_yuv_writer(p, f, forced()); },
            path, test::pattern_frames({8, 8, ColourModel::Yuv420}, 1));
  EXPECT_EQ(test::read_file(path).size(), 96U);
}

TEST(PlanarYuv, WriterLeavesNothingWithoutFinish) {
  ScratchDir dir;
  {
    auto writer = io::open_planar_yuv_writer(dir.file("out.yuv"), {8, 8, ColourModel::Yuv420}, {});
    ASSERT_TRUE(writer);
    ASSERT_TRUE((*writer)->write(test::pattern_frame({8, 8, ColourModel::Yuv420}, 0)));
  }
  EXPECT_THAT(dir.entries(), IsEmpty());
}

// --------------------------------------------------------------- separated

TEST(SeparatedYuv, RoundTripColourOddSize) {
  ScratchDir dir;
  const std::string path = dir.file("clip.y");
  const auto frames = test::pattern_frames({33, 17, ColourModel::Yuv420}, 4);
  write_all(io::open_separated_yuv_writer, path, frames);
  EXPECT_THAT(dir.entries(), ElementsAre("clip.u", "clip.v", "clip.y"));
  EXPECT_EQ(test::read_file(dir.file("clip.y")), plane_bytes(frames, 0));
  EXPECT_EQ(test::read_file(dir.file("clip.u")), plane_bytes(frames, 1));
  EXPECT_EQ(test::read_file(dir.file("clip.v")), plane_bytes(frames, 2));
  auto reader = io::open_separated_yuv_reader(path, {33, 17});
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().format, (FrameFormat{33, 17, ColourModel::Yuv420}));
  EXPECT_EQ((*reader)->info().frame_count, 4U);
  EXPECT_THAT((*reader)->info().description, HasSubstr("25 fps assumed"));
  test::expect_same_frames(read_all_reusing_planes(**reader), frames);
}

TEST(SeparatedYuv, RoundTripGreyIsLumaOnly) {
  ScratchDir dir;
  const std::string path = dir.file("grey.y");
  const auto frames = test::pattern_frames({33, 17, ColourModel::Grey}, 3);
  write_all(io::open_separated_yuv_writer, path, frames);
  EXPECT_THAT(dir.entries(), ElementsAre("grey.y"));
  auto reader = io::open_separated_yuv_reader(path, {33, 17});
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().format, (FrameFormat{33, 17, ColourModel::Grey}));
  test::expect_same_frames(read_all_reusing_planes(**reader), frames);
}

TEST(SeparatedYuv, ReadsQcifThroughDispatcher) {
  ScratchDir dir;
  const auto frames = test::pattern_frames({176, 144, ColourModel::Yuv420}, 2);
  test::write_file(dir.file("q.y"), plane_bytes(frames, 0));
  test::write_file(dir.file("q.u"), plane_bytes(frames, 1));
  test::write_file(dir.file("q.v"), plane_bytes(frames, 2));
  auto reader = open_reader(dir.file("q.y"), {});
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_THAT((*reader)->info().description, HasSubstr("176x144 (QCIF)"));
  test::expect_same_frames(read_all_reusing_planes(**reader), frames);
}

TEST(SeparatedYuv, OnlyOneChromaFileNamesTheMissingOne) {
  ScratchDir dir;
  const std::string y = dir.file("clip.y");
  test::write_file(y, std::string(176 * 144, 'y'));
  test::write_file(dir.file("clip.v"), std::string(88 * 72, 'v'));
  expect_bad_input(io::open_separated_yuv_reader(y, kQcif), dir.file("clip.u") + " is missing");
  std::filesystem::rename(dir.file("clip.v"), dir.file("clip.u"));
  expect_bad_input(io::open_separated_yuv_reader(y, kQcif), dir.file("clip.v") + " is missing");
}

TEST(SeparatedYuv, DifferingFrameCountsNameFileAndCounts) {
  ScratchDir dir;
  const std::string y = dir.file("clip.y");
  test::write_file(y, std::string(4 * 176 * 144, 'y'));
  test::write_file(dir.file("clip.u"), std::string(4 * 88 * 72, 'u'));
  test::write_file(dir.file("clip.v"), std::string(3 * 88 * 72, 'v'));
  expect_bad_input(io::open_separated_yuv_reader(y, kQcif), dir.file("clip.v") + ": 3 frames but " + y + " has 4");
  test::write_file(dir.file("clip.v"), std::string(4 * 88 * 72 + 5, 'v'));
  expect_bad_input(io::open_separated_yuv_reader(y, kQcif),
                   dir.file("clip.v") + ": 25349 bytes is not a whole number of 88x72 planes (6336 bytes each)");
  test::write_file(y, "");
  expect_bad_input(io::open_separated_yuv_reader(y, kQcif), y + ": empty file");
}

TEST(SeparatedYuv, WriterRefusesExistingOutputsWithoutForce) {
  ScratchDir dir;
  const std::string y = dir.file("out.y");
  test::write_file(dir.file("out.v"), "keep");
  auto writer = io::open_separated_yuv_writer(y, {8, 8, ColourModel::Yuv420}, {});
  ASSERT_FALSE(writer);
  EXPECT_THAT(writer.error().message, HasSubstr(dir.file("out.v") + ": exists"));
  EXPECT_THAT(dir.entries(), ElementsAre("out.v"));
  // A grey .y beside old chroma files would read as colour: refused, or with
  // force the old chroma files go.
  test::write_file(dir.file("out.u"), "keep");
  auto grey = io::open_separated_yuv_writer(y, {8, 8, ColourModel::Grey}, {});
  ASSERT_FALSE(grey);
  EXPECT_THAT(grey.error().message, HasSubstr(dir.file("out.u") + ": exists"));
  const auto frames = test::pattern_frames({8, 8, ColourModel::Grey}, 2);
  write_all([](const std::string& p, const FrameFormat& f,
               const OutputOptions&) { return io::open_separated_yuv_writer(p, f, forced()); },
            y, frames);
  EXPECT_THAT(dir.entries(), ElementsAre("out.y"));
  auto reader = io::open_separated_yuv_reader(y, {8, 8});
  ASSERT_TRUE(reader) << reader.error().message;
  test::expect_same_frames(read_all_reusing_planes(**reader), frames);
}

TEST(SeparatedYuv, WriterLeavesNothingWithoutFinish) {
  ScratchDir dir;
  for (const ColourModel model : {ColourModel::Yuv420, ColourModel::Grey}) {
    auto writer = io::open_separated_yuv_writer(dir.file("out.y"), {8, 8, model}, {});
    ASSERT_TRUE(writer) << writer.error().message;
    ASSERT_TRUE((*writer)->write(test::pattern_frame({8, 8, model}, 0)));
    writer->reset();
    EXPECT_THAT(dir.entries(), IsEmpty());
  }
  auto rgb = io::open_separated_yuv_writer(dir.file("out.y"), {8, 8, ColourModel::Rgb}, {});
  ASSERT_FALSE(rgb);
  EXPECT_THAT(rgb.error().message, HasSubstr("out.y"));
}

}  // namespace
}  // namespace stfx
