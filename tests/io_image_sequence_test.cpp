// Image sequences (OpenImageIO): round trips, naming, ordering, errors, atomic outputs.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "frame_helpers.h"
#include "io/format.h"
#include "io/readers_writers.h"
#include "test_support.h"

namespace stfx {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;

// A frame whose every byte depends on the position, channel and `seed`.
Frame make_frame(int width, int height, ColourModel model, int seed) {
  Frame frame;
  frame.allocate(FrameFormat{width, height, model});
  for (int p = 0; p < frame.format.plane_count(); ++p) {
    auto& pixels = frame.planes[static_cast<std::size_t>(p)].pixels;
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      pixels[i] = static_cast<std::uint8_t>((i * 37 + static_cast<std::size_t>(seed) * 101 + 7) % 256);
    }
  }
  return frame;
}

OutputOptions count_of(std::size_t frames, bool force = false) {
  OutputOptions options;
  options.frame_count = frames;
  options.force = force;
  return options;
}

void write_frames(const std::string& path, const std::vector<Frame>& frames, bool force = false) {
  ASSERT_FALSE(frames.empty());
  auto writer = io::open_image_sequence_writer(path, frames.front().format, count_of(frames.size(), force));
  ASSERT_TRUE(writer) << writer.error().message;
  EXPECT_EQ((*writer)->format(), frames.front().format);
  test::write_frames(**writer, frames);
}

void round_trip(const std::string& extension, ColourModel model, const std::string& kind) {
  ScratchDir dir;
  std::vector<Frame> frames;
  for (int k = 0; k < 3; ++k) frames.push_back(make_frame(13, 7, model, k));
  const std::string pattern = dir.file("f%04d." + extension);
  write_frames(pattern, frames);
  EXPECT_EQ(dir.entries(),
            (std::vector<std::string>{"f0000." + extension, "f0001." + extension, "f0002." + extension}));

  auto reader = io::open_image_sequence_reader(pattern);
  ASSERT_TRUE(reader) << reader.error().message;
  const StreamInfo& info = (*reader)->info();
  EXPECT_EQ(info.format, (FrameFormat{13, 7, model}));
  EXPECT_EQ(info.frame_count, 3u);
  EXPECT_DOUBLE_EQ(info.fps, 25.0);
  EXPECT_EQ(info.description, kind + " image sequence, 3 files");
  const std::vector<Frame> back = test::read_all(**reader);
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) test::expect_same_pixels(back[k], frames[k]);
}

TEST(ImageSequence, PngRoundTripGreyIsExact) {
  round_trip("png", ColourModel::Grey, "PNG");
}
TEST(ImageSequence, PngRoundTripGreyAlphaIsExact) {
  round_trip("png", ColourModel::GreyAlpha, "PNG");
}
TEST(ImageSequence, PngRoundTripRgbIsExact) {
  round_trip("png", ColourModel::Rgb, "PNG");
}
TEST(ImageSequence, PngRoundTripRgbaIsExact) {
  round_trip("png", ColourModel::Rgba, "PNG");
}
TEST(ImageSequence, TiffRoundTripRgbIsExact) {
  round_trip("tif", ColourModel::Rgb, "TIFF");
}
TEST(ImageSequence, TiffRoundTripRgbaIsExact) {
  round_trip("tiff", ColourModel::Rgba, "TIFF");
}
TEST(ImageSequence, TiffRoundTripGreyIsExact) {
  round_trip("tif", ColourModel::Grey, "TIFF");
}

TEST(ImageSequence, DispatchReadsPatternFolderAndSingleFile) {
  ScratchDir dir;
  write_frames(dir.file("%d.png"), {make_frame(4, 3, ColourModel::Rgb, 0), make_frame(4, 3, ColourModel::Rgb, 1)});
  for (const std::string& path : {dir.file("%d.png"), dir.path().string()}) {
    auto reader = open_reader(path, InputOptions{});
    ASSERT_TRUE(reader) << reader.error().message;
    EXPECT_EQ((*reader)->info().frame_count, 2u) << path;
  }
  auto single = open_reader(dir.file("1.png"), InputOptions{});
  ASSERT_TRUE(single) << single.error().message;
  EXPECT_EQ((*single)->info().frame_count, 1u);
  EXPECT_EQ((*single)->info().description, "PNG image");
  const auto frames = test::read_all(**single);
  ASSERT_EQ(frames.size(), 1u);
  test::expect_same_pixels(frames[0], make_frame(4, 3, ColourModel::Rgb, 1));
}

TEST(ImageSequence, FolderIsSortedNaturallyAndSkipsHiddenAndOtherFiles) {
  ScratchDir dir;
  // Written in an order that is neither natural nor lexicographic.
  const std::vector<std::pair<std::string, int>> files{{"10.png", 10}, {"2.png", 2}, {"1.png", 1}, {"100.png", 100}};
  for (const auto& [name, seed] : files) write_frames(dir.file(name), {make_frame(5, 4, ColourModel::Rgb, seed)});
  write_frames(dir.file(".hidden.png"), {make_frame(5, 4, ColourModel::Rgb, 99)});
  test::write_file(dir.file("notes.txt"), "not an image");

  auto reader = io::open_image_sequence_reader(dir.path().string());
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().frame_count, 4u);
  EXPECT_EQ((*reader)->info().description, "PNG image sequence, 4 files");
  const auto frames = test::read_all(**reader);
  ASSERT_EQ(frames.size(), 4u);
  const int expected[] = {1, 2, 10, 100};
  for (std::size_t k = 0; k < 4; ++k)
    test::expect_same_pixels(frames[k], make_frame(5, 4, ColourModel::Rgb, expected[k]));
}

TEST(ImageSequence, PatternStartingAtOne) {
  ScratchDir dir;
  for (int n = 1; n <= 3; ++n) {
    write_frames(dir.file("img_" + std::to_string(n) + ".png"), {make_frame(6, 2, ColourModel::Grey, n)});
  }
  auto reader = io::open_image_sequence_reader(dir.file("img_%d.png"));
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().frame_count, 3u);
  const auto frames = test::read_all(**reader);
  ASSERT_EQ(frames.size(), 3u);
  for (int n = 1; n <= 3; ++n) {
    test::expect_same_pixels(frames[static_cast<std::size_t>(n - 1)], make_frame(6, 2, ColourModel::Grey, n));
  }
}

TEST(ImageSequence, PatternStartingLaterIsFoundByScanningAndStopsAtAGap) {
  ScratchDir dir;
  for (int n : {7, 8, 9, 11}) {
    char name[32];
    std::snprintf(name, sizeof name, "s%03d.png", n);
    write_frames(dir.file(name), {make_frame(3, 3, ColourModel::Grey, n)});
  }
  write_frames(dir.file("s5.png"), {make_frame(3, 3, ColourModel::Grey, 5)});  // not a %03d name
  auto reader = io::open_image_sequence_reader(dir.file("s%03d.png"));
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().frame_count, 3u);  // 007..009, the gap before 011 ends it
  const auto frames = test::read_all(**reader);
  ASSERT_EQ(frames.size(), 3u);
  test::expect_same_pixels(frames[0], make_frame(3, 3, ColourModel::Grey, 7));
}

TEST(ImageSequence, SkipMovesWithoutReading) {
  ScratchDir dir;
  std::vector<Frame> frames;
  for (int k = 0; k < 4; ++k) frames.push_back(make_frame(4, 4, ColourModel::Rgb, k));
  write_frames(dir.file("%02d.png"), frames);
  auto reader = io::open_image_sequence_reader(dir.file("%02d.png"));
  ASSERT_TRUE(reader) << reader.error().message;
  ASSERT_TRUE((*reader)->skip(2));
  const auto rest = test::read_all(**reader);
  ASSERT_EQ(rest.size(), 2u);
  test::expect_same_pixels(rest[0], frames[2]);
}

TEST(ImageSequence, SizeMismatchNamesTheFile) {
  ScratchDir dir;
  write_frames(dir.file("%04d.png"), {make_frame(8, 6, ColourModel::Rgb, 0), make_frame(8, 6, ColourModel::Rgb, 1)});
  write_frames(dir.file("0002.png"), {make_frame(10, 6, ColourModel::Rgb, 2)});
  auto reader = io::open_image_sequence_reader(dir.file("%04d.png"));
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().frame_count, 3u);
  Frame frame;
  frame.allocate((*reader)->info().format);
  for (int k = 0; k < 2; ++k) {
    auto got = (*reader)->read(frame);
    ASSERT_TRUE(got && *got);
  }
  auto third = (*reader)->read(frame);
  ASSERT_FALSE(third);
  EXPECT_EQ(third.error().kind, ErrorKind::BadInput);
  EXPECT_NE(third.error().message.find(dir.file("0002.png")), std::string::npos) << third.error().message;
  EXPECT_NE(third.error().message.find("10x6"), std::string::npos) << third.error().message;
}

TEST(ImageSequence, ChannelMismatchNamesTheFile) {
  ScratchDir dir;
  write_frames(dir.file("a.png"), {make_frame(4, 4, ColourModel::Rgb, 0)});
  write_frames(dir.file("b.png"), {make_frame(4, 4, ColourModel::Rgba, 0)});
  auto reader = io::open_image_sequence_reader(dir.path().string());
  ASSERT_TRUE(reader) << reader.error().message;
  Frame frame;
  frame.allocate((*reader)->info().format);
  ASSERT_TRUE((*reader)->read(frame));
  auto second = (*reader)->read(frame);
  ASSERT_FALSE(second);
  EXPECT_NE(second.error().message.find("b.png"), std::string::npos) << second.error().message;
  EXPECT_NE(second.error().message.find("channels"), std::string::npos) << second.error().message;
}

TEST(ImageSequence, BrokenImageIsACleanError) {
  ScratchDir dir;
  test::write_file(dir.file("bad.png"), "\x89PNG\r\n\x1a\n this is not really a PNG");
  auto reader = io::open_image_sequence_reader(dir.file("bad.png"));
  ASSERT_FALSE(reader);
  EXPECT_EQ(reader.error().kind, ErrorKind::BadInput);
  EXPECT_NE(reader.error().message.find(dir.file("bad.png")), std::string::npos);
}

TEST(ImageSequence, EmptyFolderAndUnmatchedPatternAreBadInput) {
  ScratchDir dir;
  auto empty = io::open_image_sequence_reader(dir.path().string());
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().kind, ErrorKind::BadInput);
  EXPECT_NE(empty.error().message.find(dir.path().string()), std::string::npos);

  auto none = io::open_image_sequence_reader(dir.file("%04d.png"));
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().kind, ErrorKind::BadInput);
  EXPECT_NE(none.error().message.find("%04d.png"), std::string::npos);

  auto bad_pattern = io::open_image_sequence_reader(dir.file("%s.png"));
  ASSERT_FALSE(bad_pattern);
  EXPECT_EQ(bad_pattern.error().kind, ErrorKind::BadInput);
}

TEST(ImageSequence, ExistingOutputIsKeptWithoutForce) {
  ScratchDir dir;
  test::write_file(dir.file("0001.png"), "keep me");
  const FrameFormat format{4, 4, ColourModel::Rgb};
  auto writer = io::open_image_sequence_writer(dir.file("%04d.png"), format, count_of(3));
  ASSERT_FALSE(writer);
  EXPECT_EQ(writer.error().kind, ErrorKind::BadInput);
  EXPECT_NE(writer.error().message.find(dir.file("0001.png")), std::string::npos) << writer.error().message;
  EXPECT_NE(writer.error().message.find("--force"), std::string::npos);
  EXPECT_EQ(test::read_file(dir.file("0001.png")), "keep me");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"0001.png"});  // nothing else written

  test::write_file(dir.file("one.png"), "keep me too");
  auto single = io::open_image_sequence_writer(dir.file("one.png"), format, count_of(1));
  ASSERT_FALSE(single);
  EXPECT_EQ(single.error().kind, ErrorKind::BadInput);
  EXPECT_EQ(test::read_file(dir.file("one.png")), "keep me too");
}

TEST(ImageSequence, ForceOverwrites) {
  ScratchDir dir;
  test::write_file(dir.file("out.png"), "old");
  const Frame frame = make_frame(5, 5, ColourModel::Rgba, 3);
  write_frames(dir.file("out.png"), {frame}, /*force=*/true);
  auto reader = io::open_image_sequence_reader(dir.file("out.png"));
  ASSERT_TRUE(reader) << reader.error().message;
  const auto back = test::read_all(**reader);
  ASSERT_EQ(back.size(), 1u);
  test::expect_same_pixels(back[0], frame);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.png"});
}

TEST(ImageSequence, UnfinishedWriterLeavesNoFiles) {
  ScratchDir dir;
  {
    const FrameFormat format{6, 4, ColourModel::Rgb};
    auto writer = io::open_image_sequence_writer(dir.file("%04d.png"), format, count_of(3));
    ASSERT_TRUE(writer) << writer.error().message;
    ASSERT_TRUE((*writer)->write(make_frame(6, 4, ColourModel::Rgb, 0)));
    ASSERT_TRUE((*writer)->write(make_frame(6, 4, ColourModel::Rgb, 1)));
    for (const std::string& name : dir.entries()) EXPECT_EQ(name[0], '.') << name << " visible before finish()";
    EXPECT_EQ(dir.entries().size(), 2u);
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ImageSequence, WrongFrameIsRefusedAndLeavesNoFiles) {
  ScratchDir dir;
  {
    auto writer =
        io::open_image_sequence_writer(dir.file("%04d.png"), FrameFormat{6, 4, ColourModel::Rgb}, count_of(2));
    ASSERT_TRUE(writer) << writer.error().message;
    ASSERT_TRUE((*writer)->write(make_frame(6, 4, ColourModel::Rgb, 0)));
    EXPECT_FALSE((*writer)->write(make_frame(7, 4, ColourModel::Rgb, 1)));
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ImageSequence, SingleNameRefusesTwoFrames) {
  ScratchDir dir;
  const FrameFormat format{4, 4, ColourModel::Rgb};
  auto writer = io::open_image_sequence_writer(dir.file("out.png"), format, count_of(2));
  ASSERT_FALSE(writer);
  EXPECT_EQ(writer.error().kind, ErrorKind::BadInput);
  EXPECT_NE(writer.error().message.find(dir.file("out.png")), std::string::npos);
  EXPECT_NE(writer.error().message.find("%04d"), std::string::npos) << writer.error().message;

  // Not announced: the second write() is refused instead.
  auto unannounced = io::open_image_sequence_writer(dir.file("out.png"), format, count_of(0));
  ASSERT_TRUE(unannounced) << unannounced.error().message;
  ASSERT_TRUE((*unannounced)->write(make_frame(4, 4, ColourModel::Rgb, 0)));
  auto second = (*unannounced)->write(make_frame(4, 4, ColourModel::Rgb, 1));
  ASSERT_FALSE(second);
  EXPECT_EQ(second.error().kind, ErrorKind::BadInput);
}

TEST(ImageSequence, YuvFramesAreRefused) {
  ScratchDir dir;
  auto writer =
      io::open_image_sequence_writer(dir.file("%04d.png"), FrameFormat{4, 4, ColourModel::Yuv420}, count_of(1));
  ASSERT_FALSE(writer);
  EXPECT_EQ(writer.error().kind, ErrorKind::BadInput);
}

}  // namespace
}  // namespace stfx
