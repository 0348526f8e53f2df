// Video files (FFmpeg): lossless and H.264 round trips, YUV input, errors, real footage.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

extern "C" {
#include <libavcodec/avcodec.h>
}

#include "frame_helpers.h"
#include "io/format.h"
#include "io/readers_writers.h"
#include "sampling/colour.h"
#include "test_support.h"

namespace stfx {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;

bool have_x264() {
  return avcodec_find_encoder_by_name("libx264") != nullptr;
}

// A smooth background with a bright square that moves with k.
Frame moving_square(int width, int height, int k) {
  Frame frame;
  frame.allocate(FrameFormat{width, height, ColourModel::Rgb});
  const int size = std::max(4, width / 6);
  const int x0 = (k * 5) % std::max(1, width - size);
  const int y0 = (k * 3) % std::max(1, height - size);
  for (int y = 0; y < height; ++y) {
    std::uint8_t* row = frame.planes[0].row(y);
    for (int x = 0; x < width; ++x) {
      const bool inside = x >= x0 && x < x0 + size && y >= y0 && y < y0 + size;
      row[3 * x + 0] = static_cast<std::uint8_t>(inside ? 230 : 40 + x * 120 / width);
      row[3 * x + 1] = static_cast<std::uint8_t>(inside ? 200 : 60 + y * 100 / height);
      row[3 * x + 2] = static_cast<std::uint8_t>(inside ? 40 : 90 + (x + y) * 50 / (width + height));
    }
  }
  return frame;
}

// Y: a gradient with a moving block; U, V: gentle gradients.
Frame yuv_frame(int width, int height, int k) {
  Frame frame;
  frame.allocate(FrameFormat{width, height, ColourModel::Yuv420});
  for (int p = 0; p < 3; ++p) {
    Image& plane = frame.planes[static_cast<std::size_t>(p)];
    for (int y = 0; y < plane.layout.height; ++y) {
      for (int x = 0; x < plane.layout.width; ++x) {
        int value = 0;
        if (p == 0) {
          const bool block = x / 8 == k % 4 && y / 8 == 1;
          value = block ? 200 : 40 + (x + y) * 2;
        } else {
          value = (p == 1 ? 110 : 140) + x / 2 - y / 3;
        }
        plane.row(y)[x] = static_cast<std::uint8_t>(std::clamp(value, 16, 235));
      }
    }
  }
  return frame;
}

OutputOptions options_for(std::size_t frames, double fps, const std::string& codec = "") {
  OutputOptions options;
  options.frame_count = frames;
  options.fps = fps;
  options.video_codec = codec;
  return options;
}

void write_video(const std::string& path, const std::vector<Frame>& frames, const OutputOptions& options) {
  ASSERT_FALSE(frames.empty());
  auto writer = io::open_video_writer(path, frames.front().format, options);
  ASSERT_TRUE(writer) << writer.error().message;
  EXPECT_EQ((*writer)->format(), frames.front().format);
  test::write_frames(**writer, frames);
}

double mean_abs_error(const Frame& a, const Frame& b) {
  EXPECT_EQ(a.format, b.format);
  const auto& pa = a.planes[0].pixels;
  const auto& pb = b.planes[0].pixels;
  if (pa.size() != pb.size() || pa.empty()) return 1e9;
  double sum = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) sum += std::abs(int{pa[i]} - int{pb[i]});
  return sum / static_cast<double>(pa.size());
}

std::vector<Frame> squares(int width, int height, int count) {
  std::vector<Frame> frames;
  for (int k = 0; k < count; ++k) frames.push_back(moving_square(width, height, k));
  return frames;
}

TEST(Video, Ffv1MkvRoundTripIsExact) {
  ScratchDir dir;
  const std::string path = dir.file("square.mkv");
  const auto frames = squares(64, 48, 10);
  write_video(path, frames, options_for(10, 25.0, "ffv1"));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"square.mkv"});

  auto reader = io::open_video_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  const StreamInfo& info = (*reader)->info();
  EXPECT_EQ(info.format, (FrameFormat{64, 48, ColourModel::Rgb}));
  EXPECT_DOUBLE_EQ(info.fps, 25.0);
  EXPECT_EQ(info.frame_count, 10u);  // Matroska has no frame count: counted from the packets
  EXPECT_EQ(info.description, "FFV1 in MKV");
  const auto back = test::read_all(**reader);
  ASSERT_EQ(back.size(), 10u);
  for (std::size_t k = 0; k < back.size(); ++k) {
    EXPECT_EQ(back[k].planes[0].pixels, frames[k].planes[0].pixels) << "frame " << k;
  }
}

TEST(Video, Ffv1OddSizeGreyAndYuvAreExact) {
  ScratchDir dir;
  // Grey: stored as gray, read back as grey, exactly (one channel, not three).
  Frame grey;
  grey.allocate(FrameFormat{33, 17, ColourModel::Grey});
  for (std::size_t i = 0; i < grey.planes[0].pixels.size(); ++i) {
    grey.planes[0].pixels[i] = static_cast<std::uint8_t>(i * 7);
  }
  write_video(dir.file("grey.mkv"), {grey, grey}, options_for(2, 25.0, "ffv1"));
  auto reader = io::open_video_reader(dir.file("grey.mkv"));
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().format, grey.format);
  auto back = test::read_all(**reader);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].planes[0].pixels, grey.planes[0].pixels);

  // YUV 4:2:0 of odd size goes in without conversion; read back matches stfx's BT.601 conversion.
  const std::vector<Frame> yuv{yuv_frame(33, 17, 0), yuv_frame(33, 17, 1)};
  write_video(dir.file("yuv.mkv"), yuv, options_for(2, 25.0, "ffv1"));
  reader = io::open_video_reader(dir.file("yuv.mkv"));
  ASSERT_TRUE(reader) << reader.error().message;
  back = test::read_all(**reader);
  ASSERT_EQ(back.size(), 2u);
  Frame expected;
  expected.allocate(FrameFormat{33, 17, ColourModel::Rgb});
  for (int y = 0; y < 17; ++y) {
    for (int x = 0; x < 33; ++x) {
      yuv_to_rgb(yuv[1].planes[0].row(y)[x], yuv[1].planes[1].row(y / 2)[x / 2], yuv[1].planes[2].row(y / 2)[x / 2],
                 expected.planes[0].row(y) + 3 * x);
    }
  }
  EXPECT_LT(mean_abs_error(back[1], expected), 1.5);
}

TEST(Video, H264Mp4RoundTrip) {
  if (!have_x264()) GTEST_SKIP() << "FFmpeg has no libx264 encoder";
  ScratchDir dir;
  const std::string path = dir.file("square.mp4");
  const auto frames = squares(128, 96, 10);
  write_video(path, frames, options_for(10, 29.97));
  auto reader = io::open_video_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  const StreamInfo& info = (*reader)->info();
  EXPECT_EQ(info.format, (FrameFormat{128, 96, ColourModel::Rgb}));
  EXPECT_NEAR(info.fps, 30000.0 / 1001.0, 1e-6);
  EXPECT_EQ(info.frame_count, 10u);
  EXPECT_EQ(info.description, "H.264 in MP4");
  const auto back = test::read_all(**reader);
  ASSERT_EQ(back.size(), 10u);
  for (std::size_t k = 0; k < back.size(); ++k) EXPECT_LT(mean_abs_error(back[k], frames[k]), 3.0) << "frame " << k;
}

TEST(Video, H264OddSizeUses444) {
  if (!have_x264()) GTEST_SKIP() << "FFmpeg has no libx264 encoder";
  ScratchDir dir;
  const std::string path = dir.file("odd.mkv");
  const auto frames = squares(65, 49, 4);
  write_video(path, frames, options_for(4, 12.5));
  auto reader = io::open_video_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().format, (FrameFormat{65, 49, ColourModel::Rgb}));
  EXPECT_DOUBLE_EQ((*reader)->info().fps, 12.5);
  const auto back = test::read_all(**reader);
  ASSERT_EQ(back.size(), 4u);
  for (std::size_t k = 0; k < back.size(); ++k) EXPECT_LT(mean_abs_error(back[k], frames[k]), 3.0) << "frame " << k;
}

TEST(Video, Yuv420FramesIntoMp4) {
  ScratchDir dir;
  const std::string path = dir.file("yuv.mp4");
  std::vector<Frame> frames;
  for (int k = 0; k < 6; ++k) frames.push_back(yuv_frame(64, 32, k));
  write_video(path, frames, options_for(6, 25.0));  // H.264, or the PNG fallback without libx264
  auto reader = io::open_video_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().format, (FrameFormat{64, 32, ColourModel::Rgb}));
  EXPECT_EQ((*reader)->info().frame_count, 6u);
  const auto back = test::read_all(**reader);
  ASSERT_EQ(back.size(), 6u);
  for (std::size_t k = 0; k < back.size(); ++k) {
    Frame expected;
    expected.allocate(FrameFormat{64, 32, ColourModel::Rgb});
    for (int y = 0; y < 32; ++y) {
      for (int x = 0; x < 64; ++x) {
        yuv_to_rgb(frames[k].planes[0].row(y)[x], frames[k].planes[1].row(y / 2)[x / 2],
                   frames[k].planes[2].row(y / 2)[x / 2], expected.planes[0].row(y) + 3 * x);
      }
    }
    EXPECT_LT(mean_abs_error(back[k], expected), 3.0) << "frame " << k;
  }
}

TEST(Video, LosslessFallbackInMp4IsExact) {
  ScratchDir dir;
  const std::string path = dir.file("png.mp4");
  const auto frames = squares(40, 30, 3);
  write_video(path, frames, options_for(3, 25.0, "png"));
  auto reader = io::open_video_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().description, "PNG in MP4");
  const auto back = test::read_all(**reader);
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(back[k].planes[0].pixels, frames[k].planes[0].pixels);
}

TEST(Video, CodecTheContainerCannotHoldIsBadInput) {
  ScratchDir dir;
  auto writer =
      io::open_video_writer(dir.file("x.mp4"), FrameFormat{16, 16, ColourModel::Rgb}, options_for(1, 25.0, "ffv1"));
  ASSERT_FALSE(writer);
  EXPECT_EQ(writer.error().kind, ErrorKind::BadInput);
  EXPECT_NE(writer.error().message.find(".mkv"), std::string::npos) << writer.error().message;
  auto unknown = io::open_video_writer(dir.file("x.mkv"), FrameFormat{16, 16, ColourModel::Rgb},
                                       options_for(1, 25.0, "no-such-codec"));
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().kind, ErrorKind::BadInput);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(Video, ExistingOutputIsKeptWithoutForce) {
  ScratchDir dir;
  const std::string path = dir.file("out.mkv");
  test::write_file(path, "keep me");
  auto writer = io::open_video_writer(path, FrameFormat{16, 16, ColourModel::Rgb}, options_for(1, 25.0, "ffv1"));
  ASSERT_FALSE(writer);
  EXPECT_EQ(writer.error().kind, ErrorKind::BadInput);
  EXPECT_NE(writer.error().message.find(path), std::string::npos);
  EXPECT_EQ(test::read_file(path), "keep me");

  OutputOptions force = options_for(2, 25.0, "ffv1");
  force.force = true;
  write_video(path, squares(16, 16, 2), force);
  auto reader = io::open_video_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().frame_count, 2u);
}

TEST(Video, UnfinishedWriterLeavesNoFiles) {
  ScratchDir dir;
  {
    auto writer =
        io::open_video_writer(dir.file("out.mp4"), FrameFormat{32, 32, ColourModel::Rgb}, options_for(5, 25.0));
    ASSERT_TRUE(writer) << writer.error().message;
    for (const Frame& frame : squares(32, 32, 3)) ASSERT_TRUE((*writer)->write(frame));
    for (const std::string& name : dir.entries()) EXPECT_EQ(name[0], '.') << name << " visible before finish()";
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(Video, NonVideoFileIsBadInputNamingThePath) {
  ScratchDir dir;
  const std::string path = dir.file("x.mp4");
  test::write_file(path, "This is a text file, not a video.\nSecond line.\n");
  auto reader = io::open_video_reader(path);
  ASSERT_FALSE(reader);
  EXPECT_EQ(reader.error().kind, ErrorKind::BadInput);
  EXPECT_NE(reader.error().message.find(path), std::string::npos) << reader.error().message;
  EXPECT_EQ(reader.error().message.find('\n'), std::string::npos);

  auto missing = io::open_video_reader(dir.file("missing.mp4"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().kind, ErrorKind::BadInput);
}

// Either a clean BadInput naming the file, or fewer frames than written.
void expect_truncation_handled(const std::string& path, std::size_t written) {
  const std::string whole = test::read_file(path);
  ASSERT_GT(whole.size(), 100u);
  test::write_file(path, whole.substr(0, whole.size() / 2));
  auto reader = io::open_video_reader(path);
  if (!reader) {
    EXPECT_EQ(reader.error().kind, ErrorKind::BadInput);
    EXPECT_NE(reader.error().message.find(path), std::string::npos) << reader.error().message;
    return;
  }
  Frame frame;
  frame.allocate((*reader)->info().format);
  std::size_t frames = 0;
  while (true) {
    auto got = (*reader)->read(frame);
    if (!got) {
      EXPECT_EQ(got.error().kind, ErrorKind::BadInput);
      EXPECT_NE(got.error().message.find(path), std::string::npos) << got.error().message;
      break;
    }
    if (!*got) break;
    ++frames;
  }
  EXPECT_LT(frames, written);
}

TEST(Video, TruncatedFilesDoNotCrash) {
  ScratchDir dir;
  write_video(dir.file("cut.mp4"), squares(96, 64, 30), options_for(30, 25.0));
  expect_truncation_handled(dir.file("cut.mp4"), 30);
  write_video(dir.file("cut.mkv"), squares(96, 64, 30), options_for(30, 25.0, "ffv1"));
  expect_truncation_handled(dir.file("cut.mkv"), 30);
}

std::string car_detection_path() {
  if (const char* dir = std::getenv("STFX_MEDIA_DIR")) return std::string(dir) + "/car-detection.mp4";
  return STFX_SOURCE_DIR "/tests/data/media/car-detection.mp4";  // bundled, CC BY 4.0
}

TEST(Video, RealFootageCarDetection) {
  const std::string path = car_detection_path();
  if (!fs::exists(path)) GTEST_SKIP() << path << " is missing (set STFX_MEDIA_DIR to the folder holding it)";
  auto reader = open_reader(path, InputOptions{});
  ASSERT_TRUE(reader) << reader.error().message;
  const StreamInfo& info = (*reader)->info();
  EXPECT_EQ(info.format, (FrameFormat{768, 432, ColourModel::Rgb}));
  EXPECT_DOUBLE_EQ(info.fps, 12.5);
  EXPECT_EQ(info.frame_count, 377u);
  EXPECT_EQ(info.description, "H.264 in MP4");
  Frame frame;
  frame.allocate(info.format);
  std::vector<std::uint8_t> first;
  for (int k = 0; k < 3; ++k) {
    auto got = (*reader)->read(frame);
    ASSERT_TRUE(got) << got.error().message;
    ASSERT_TRUE(*got);
    double mean = 0;
    for (std::uint8_t v : frame.planes[0].pixels) mean += v;
    mean /= static_cast<double>(frame.planes[0].pixels.size());
    EXPECT_GT(mean, 10.0);  // a real picture, neither black nor white
    EXPECT_LT(mean, 245.0);
    if (k == 0) first = frame.planes[0].pixels;
  }
  // Skipping lands on later frames; the stream ends after exactly 377.
  ASSERT_TRUE((*reader)->skip(370));
  std::size_t rest = 0;
  while (true) {
    auto got = (*reader)->read(frame);
    ASSERT_TRUE(got) << got.error().message;
    if (!*got) break;
    ++rest;
  }
  EXPECT_EQ(rest, 4u);
  EXPECT_NE(frame.planes[0].pixels, first);
}

TEST(Video, TruncatedRealFootageDoesNotCrash) {
  const std::string source = car_detection_path();
  if (!fs::exists(source)) GTEST_SKIP() << source << " is missing (set STFX_MEDIA_DIR to the folder holding it)";
  ScratchDir dir;
  const std::string path = dir.file("half.mp4");  // its index comes first: the samples end mid-stream
  test::write_file(path, test::read_file(source));
  expect_truncation_handled(path, 377);
}

}  // namespace
}  // namespace stfx
