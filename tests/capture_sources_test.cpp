// Frame sources (capture/): the spec parser and its errors, file replay of
// every format, timestamps, looping, scaling, the virtual scenes, fallback.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

extern "C" {
#include <libavcodec/avcodec.h>
}

#include "frame_helpers.h"
#include "io/format.h"
#include "sampling/colour.h"
#include "sources.h"
#include "test_support.h"

namespace stfx {
namespace {

using test::ScratchDir;

struct Replay {
  std::vector<Frame> frames;
  std::vector<double> timestamps;
};

// Up to `limit` frames of an open source, asserting each step succeeds.
Replay take(FrameSource& source, std::size_t limit) {
  Replay replay;
  Frame frame;
  frame.allocate(source.info().format);
  for (std::size_t k = 0; k < limit; ++k) {
    double timestamp = -1;
    auto got = source.next(frame, timestamp);
    EXPECT_TRUE(got) << got.error().message;
    if (!got || !*got) break;
    EXPECT_EQ(frame.format, source.info().format);
    replay.frames.push_back(frame);
    replay.timestamps.push_back(timestamp);
  }
  return replay;
}

std::unique_ptr<FrameSource> open_ok(const std::string& spec, const SourceOpenOptions& options = {}) {
  auto source = open_source(spec, options);
  EXPECT_TRUE(source) << spec << ": " << source.error().message;
  if (!source) return nullptr;
  EXPECT_EQ((*source)->info().format.model, ColourModel::Rgb);
  EXPECT_FALSE((*source)->info().live);
  return std::move(*source);
}

Replay replay(const std::string& spec, std::size_t limit = 1000) {
  auto source = open_ok(spec);
  if (!source) return {};
  return take(*source, limit);
}

std::string spec_error_of(const std::string& spec) {
  auto parsed = parse_source_spec(spec);
  EXPECT_FALSE(parsed) << spec;
  if (parsed) return "";
  EXPECT_EQ(parsed.error().kind, ErrorKind::BadInput);
  return parsed.error().message;
}

Frame to_rgb(const Frame& in) {
  Frame out;
  out.allocate(FrameFormat{in.format.width, in.format.height, ColourModel::Rgb});
  convert_frame(in, out);
  return out;
}

std::vector<Frame> to_rgb(const std::vector<Frame>& in) {
  std::vector<Frame> out;
  for (const Frame& frame : in) out.push_back(to_rgb(frame));
  return out;
}

void write_file_frames(const std::string& path, const std::vector<Frame>& frames, const std::string& codec = "") {
  OutputOptions options;
  options.fps = 25;
  options.frame_count = frames.size();
  options.video_codec = codec;
  auto writer = open_writer(path, frames.front().format, options);
  ASSERT_TRUE(writer) << writer.error().message;
  test::write_frames(**writer, frames);
}

double mean_abs_difference(const Frame& a, const Frame& b) {
  EXPECT_EQ(a.format, b.format);
  const auto& pa = a.planes[0].pixels;
  const auto& pb = b.planes[0].pixels;
  if (pa.size() != pb.size() || pa.empty()) return 1e9;
  double sum = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) sum += std::abs(int{pa[i]} - int{pb[i]});
  return sum / static_cast<double>(pa.size());
}

// Smooth frames for lossy video, which cannot keep the pattern's fine detail.
std::vector<Frame> smooth_frames(int width, int height, int count) {
  std::vector<Frame> frames;
  for (int k = 0; k < count; ++k) {
    Frame frame;
    frame.allocate(FrameFormat{width, height, ColourModel::Rgb});
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        std::uint8_t* p = frame.planes[0].row(y) + 3 * x;
        p[0] = static_cast<std::uint8_t>(40 + (x * 150) / width + 4 * k);
        p[1] = static_cast<std::uint8_t>(60 + (y * 120) / height);
        p[2] = static_cast<std::uint8_t>(200 - ((x + y) * 100) / (width + height));
      }
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

void expect_timestamps(const std::vector<double>& timestamps, double fps) {
  for (std::size_t k = 0; k < timestamps.size(); ++k) {
    EXPECT_DOUBLE_EQ(timestamps[k], static_cast<double>(k) / fps) << "frame " << k;
  }
}

// ---- spec parsing ----

TEST(SourceSpec, ParsesSchemeTargetAndParamsInOrder) {
  auto spec = parse_source_spec("file:clips/a b.mp4?loop=1&fps=12.5&size=320x180");
  ASSERT_TRUE(spec) << spec.error().message;
  EXPECT_EQ(spec->scheme, "file");
  EXPECT_EQ(spec->target, "clips/a b.mp4");
  using Param = std::pair<std::string, std::string>;
  EXPECT_EQ(spec->params, (std::vector<Param>{{"loop", "1"}, {"fps", "12.5"}, {"size", "320x180"}}));
  ASSERT_NE(spec->param("fps"), nullptr);
  EXPECT_EQ(*spec->param("fps"), "12.5");
  EXPECT_EQ(spec->param("format"), nullptr);

  auto scene = parse_source_spec("virtual:walker?size=16x16&fps=1000&seed=7&frames=0");
  ASSERT_TRUE(scene) << scene.error().message;
  EXPECT_EQ(scene->scheme, "virtual");
  EXPECT_EQ(scene->target, "walker");
  EXPECT_EQ(scene->params.size(), 4u);
}

TEST(SourceSpec, TextWithoutSchemeIsAFilePathTakenWhole) {
  for (const std::string text : {"clip.mp4", "/tmp/x:y/clip.y4m", "frames/%04d.png", "odd?name.mp4", "./a:b.mkv"}) {
    auto spec = parse_source_spec(text);
    ASSERT_TRUE(spec) << text << ": " << spec.error().message;
    EXPECT_EQ(spec->scheme, "file");
    EXPECT_EQ(spec->target, text);
    EXPECT_TRUE(spec->params.empty());
  }
}

TEST(SourceSpec, EveryErrorNamesTheSpecAndTheProblem) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "source \"\": empty source (expected file:PATH or virtual:NAME)"},
      {"rtsp:cam",
       "source \"rtsp:cam\": unknown scheme 'rtsp:' (known: file:, virtual:, v4l2:, libcamera:, faulty:; write a "
       "path containing ':' as file:PATH)"},
      {"file:", "source \"file:\": no path after 'file:'"},
      {"virtual:?fps=2", "source \"virtual:?fps=2\": no scene after 'virtual:'"},
      {"virtual:cube", "source \"virtual:cube\": unknown scene 'cube' (known: shapes, walker, noise)"},
      {"file:x.mp4?", "source \"file:x.mp4?\": nothing after '?' (expected key=value&key=value)"},
      {"file:x.mp4?loop", "source \"file:x.mp4?loop\": parameter 'loop' has no value (expected key=value)"},
      {"file:x.mp4?=1", "source \"file:x.mp4?=1\": parameter '=1' has no name (expected key=value)"},
      {"file:x.mp4?loop=", "source \"file:x.mp4?loop=\": parameter 'loop' has an empty value"},
      {"file:x.mp4?loop=1&&fps=2", "source \"file:x.mp4?loop=1&&fps=2\": empty parameter (a stray '&')"},
      {"file:x.mp4?loop=1&loop=0", "source \"file:x.mp4?loop=1&loop=0\": parameter 'loop' is given twice"},
      {"file:x.mp4?speed=2",
       "source \"file:x.mp4?speed=2\": unknown parameter 'speed' for file: (it takes loop, fps, format, yuv, size)"},
      {"virtual:noise?loop=1",
       "source \"virtual:noise?loop=1\": unknown parameter 'loop' for virtual: (it takes size, fps, seed, frames)"},
      {"file:x.mp4?loop=2", "source \"file:x.mp4?loop=2\": loop must be 0 or 1, not '2'"},
      {"file:x.mp4?fps=fast", "source \"file:x.mp4?fps=fast\": fps=fast is not a number"},
      {"file:x.mp4?fps=0", "source \"file:x.mp4?fps=0\": fps=0 is outside 0.1..1000"},
      {"virtual:shapes?fps=1001", "source \"virtual:shapes?fps=1001\": fps=1001 is outside 0.1..1000"},
      {"file:x.mp4?format=mpeg",
       "source \"file:x.mp4?format=mpeg\": format=mpeg is not one of auto, qcif, yuv420, y4m, raw"},
      {"file:x.yuv?yuv=176", "source \"file:x.yuv?yuv=176\": yuv=176 is not a size (expected WxH, e.g. 640x360)"},
      {"virtual:shapes?size=15x100",
       "source \"virtual:shapes?size=15x100\": size=15x100 is outside 16..7680 x 16..4320"},
      {"virtual:shapes?size=640x4321",
       "source \"virtual:shapes?size=640x4321\": size=640x4321 is outside 16..7680 x 16..4320"},
      {"virtual:shapes?seed=-1", "source \"virtual:shapes?seed=-1\": seed=-1 is not a whole number (digits only)"},
      {"virtual:shapes?frames=1.5",
       "source \"virtual:shapes?frames=1.5\": frames=1.5 is not a whole number (digits only)"},
  };
  for (const auto& [spec, message] : cases) EXPECT_EQ(spec_error_of(spec), message);
}

TEST(SourceSpec, OpenReportsTheSpecErrorAndTheReaderError) {
  auto bad = open_source("virtual:shapes?fps=0");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "source \"virtual:shapes?fps=0\": fps=0 is outside 0.1..1000");
  ScratchDir dir;
  auto missing = open_source("file:" + dir.file("none.y4m"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().kind, ErrorKind::BadInput);
  EXPECT_NE(missing.error().message.find("none.y4m"), std::string::npos) << missing.error().message;
}

// ---- file replay ----

TEST(FileSource, Y4mReplaysConvertedToRgbAtTheFileRate) {
  ScratchDir dir;
  const auto frames = test::pattern_frames(FrameFormat{32, 16, ColourModel::Yuv420}, 4);
  write_file_frames(dir.file("clip.y4m"), frames);
  auto source = open_ok("file:" + dir.file("clip.y4m"));
  ASSERT_TRUE(source);
  EXPECT_EQ(source->info().format, (FrameFormat{32, 16, ColourModel::Rgb}));
  EXPECT_DOUBLE_EQ(source->info().fps, 25.0);
  EXPECT_NE(source->info().description.find("clip.y4m"), std::string::npos);
  const Replay got = take(*source, 100);
  test::expect_same_frames(got.frames, to_rgb(frames));
  expect_timestamps(got.timestamps, 25.0);
}

TEST(FileSource, ImageSequenceReplaysExactly) {
  ScratchDir dir;
  const auto frames = test::pattern_frames(FrameFormat{24, 10, ColourModel::Rgb}, 3);
  write_file_frames(dir.file("f%03d.png"), frames);
  const Replay got = replay("file:" + dir.file("f%03d.png"));
  test::expect_same_frames(got.frames, frames);
  // A plain path (no scheme) is a file too.
  test::expect_same_frames(replay(dir.file("f%03d.png")).frames, frames);
}

TEST(FileSource, GreyImagesBecomeRgb) {
  ScratchDir dir;
  const auto frames = test::pattern_frames(FrameFormat{20, 8, ColourModel::Grey}, 2);
  write_file_frames(dir.file("g%02d.png"), frames);
  test::expect_same_frames(replay("file:" + dir.file("g%02d.png")).frames, to_rgb(frames));
}

TEST(FileSource, SeparatedYuvPlanarYuvAndRawReplay) {
  ScratchDir dir;
  const auto yuv = test::pattern_frames(FrameFormat{30, 14, ColourModel::Yuv420}, 3);
  write_file_frames(dir.file("sep.y"), yuv);
  test::expect_same_frames(replay("file:" + dir.file("sep.y") + "?yuv=30x14").frames, to_rgb(yuv));
  write_file_frames(dir.file("planar.yuv"), yuv);
  test::expect_same_frames(replay("file:" + dir.file("planar.yuv") + "?yuv=30x14").frames, to_rgb(yuv));
  // format= forces the reader whatever the name says.
  test::expect_same_frames(replay("file:" + dir.file("planar.yuv") + "?format=yuv420&yuv=30x14").frames, to_rgb(yuv));

  const auto grey = test::pattern_frames(FrameFormat{17, 9, ColourModel::Grey}, 5);
  write_file_frames(dir.file("vol.raw"), grey);
  test::expect_same_frames(replay("file:" + dir.file("vol.raw")).frames, to_rgb(grey));
  test::expect_same_frames(replay("file:" + dir.file("vol.raw") + "?format=raw").frames, to_rgb(grey));
}

TEST(FileSource, LosslessMkvIsExact) {
  ScratchDir dir;
  const auto frames = smooth_frames(48, 32, 6);
  write_file_frames(dir.file("clip.mkv"), frames, "ffv1");
  const Replay got = replay("file:" + dir.file("clip.mkv"));
  test::expect_same_frames(got.frames, frames);
  expect_timestamps(got.timestamps, 25.0);
}

TEST(FileSource, LossyMp4IsClose) {
  ScratchDir dir;
  const auto frames = smooth_frames(64, 48, 8);
  write_file_frames(dir.file("clip.mp4"), frames);  // H.264 where FFmpeg has it
  const Replay got = replay("file:" + dir.file("clip.mp4"));
  ASSERT_EQ(got.frames.size(), frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_LT(mean_abs_difference(got.frames[k], frames[k]), 4.0) << "frame " << k;
  }
}

TEST(FileSource, ForcedFpsSetsTheTimestamps) {
  ScratchDir dir;
  write_file_frames(dir.file("clip.y4m"), test::pattern_frames(FrameFormat{16, 16, ColourModel::Yuv420}, 5));
  auto source = open_ok("file:" + dir.file("clip.y4m") + "?fps=10");
  ASSERT_TRUE(source);
  EXPECT_DOUBLE_EQ(source->info().fps, 10.0);
  const Replay got = take(*source, 100);
  EXPECT_EQ(got.frames.size(), 5u);
  expect_timestamps(got.timestamps, 10.0);
}

TEST(FileSource, LoopRepeatsTheFramesAndKeepsCounting) {
  ScratchDir dir;
  const auto frames = test::pattern_frames(FrameFormat{16, 8, ColourModel::Yuv420}, 3);
  write_file_frames(dir.file("clip.y4m"), frames);
  const auto rgb = to_rgb(frames);
  const Replay got = replay("file:" + dir.file("clip.y4m") + "?loop=1", 11);
  ASSERT_EQ(got.frames.size(), 11u);
  for (std::size_t k = 0; k < got.frames.size(); ++k) {
    SCOPED_TRACE("frame " + std::to_string(k));
    test::expect_same_pixels(got.frames[k], rgb[k % 3]);
  }
  expect_timestamps(got.timestamps, 25.0);
  // Without loop the same file ends.
  EXPECT_EQ(replay("file:" + dir.file("clip.y4m") + "?loop=0").frames.size(), 3u);
}

TEST(FileSource, LoopingAFileWithoutFramesFails) {
  // Every reader but video refuses an empty file at open; a video container
  // holding no frames opens and ends at once (AVI with PNG does here; which
  // containers can be written empty depends on the FFmpeg build).
  ScratchDir dir;
  std::string path;
  const std::vector<std::pair<std::string, std::string>> candidates = {
      {"empty.avi", "png"}, {"empty2.avi", "ffv1"}, {"empty.mkv", "rawvideo"}};
  for (const auto& [name, codec] : candidates) {
    OutputOptions options;
    options.video_codec = codec;
    auto writer = open_writer(dir.file(name), FrameFormat{16, 16, ColourModel::Rgb}, options);
    if (writer && (*writer)->finish() && open_reader(dir.file(name), {})) {
      path = dir.file(name);
      break;
    }
  }
  if (path.empty()) GTEST_SKIP() << "no empty video can be written and read here";
  auto source = open_ok("file:" + path + "?loop=1");
  ASSERT_TRUE(source);
  Frame frame;
  frame.allocate(source->info().format);
  double timestamp = 0;
  auto got = source->next(frame, timestamp);
  ASSERT_FALSE(got);
  EXPECT_EQ(got.error().message, "source \"file:" + path + "?loop=1\": the file has no frames to loop");
}

TEST(FileSource, SizeScalesToTheSizeAsked) {
  ScratchDir dir;
  // Left half red, right half blue: scaling keeps each side's colour.
  Frame halves;
  halves.allocate(FrameFormat{32, 16, ColourModel::Rgb});
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 32; ++x) {
      std::uint8_t* p = halves.planes[0].row(y) + 3 * x;
      p[0] = x < 16 ? 250 : 0;
      p[1] = 0;
      p[2] = x < 16 ? 0 : 250;
    }
  }
  write_file_frames(dir.file("h%02d.png"), {halves, halves});
  const Replay got = replay("file:" + dir.file("h%02d.png") + "?size=64x40");
  ASSERT_EQ(got.frames.size(), 2u);
  const Frame& big = got.frames[0];
  EXPECT_EQ(big.format, (FrameFormat{64, 40, ColourModel::Rgb}));
  const std::uint8_t* left = big.planes[0].row(20) + 3 * 5;
  const std::uint8_t* right = big.planes[0].row(20) + 3 * 58;
  EXPECT_NEAR(left[0], 250, 2);
  EXPECT_NEAR(left[2], 0, 2);
  EXPECT_NEAR(right[0], 0, 2);
  EXPECT_NEAR(right[2], 250, 2);

  // The open option wins over size= (a fallback matching its primary).
  SourceOpenOptions options;
  options.size = std::pair{20, 12};
  auto source = open_ok("file:" + dir.file("h%02d.png") + "?size=64x40", options);
  ASSERT_TRUE(source);
  EXPECT_EQ(source->info().format, (FrameFormat{20, 12, ColourModel::Rgb}));
  EXPECT_EQ(take(*source, 5).frames.at(1).format, (FrameFormat{20, 12, ColourModel::Rgb}));
}

// ---- virtual scenes ----

TEST(VirtualSource, DefaultsAndTimestamps) {
  auto source = open_ok("virtual:shapes");
  ASSERT_TRUE(source);
  EXPECT_EQ(source->info().format, (FrameFormat{640, 360, ColourModel::Rgb}));
  EXPECT_DOUBLE_EQ(source->info().fps, 30.0);
  EXPECT_EQ(source->info().description, "virtual:shapes 640x360 at 30 fps");
  expect_timestamps(take(*source, 20).timestamps, 30.0);
  auto fast = open_ok("virtual:noise?fps=50&size=32x16");
  ASSERT_TRUE(fast);
  expect_timestamps(take(*fast, 20).timestamps, 50.0);
}

TEST(VirtualSource, FramesEndsTheStream) {
  EXPECT_EQ(replay("virtual:walker?frames=7&size=64x32").frames.size(), 7u);
  EXPECT_EQ(replay("virtual:noise?size=16x16", 40).frames.size(), 40u);  // frames=0: endless
}

TEST(VirtualSource, EverySceneIsDeterministicForASeedAndMoves) {
  for (const std::string scene : {"shapes", "walker", "noise"}) {
    SCOPED_TRACE(scene);
    const std::string spec = "virtual:" + scene + "?size=160x90&seed=3";
    const Replay a = replay(spec, 12);
    const Replay b = replay(spec, 12);
    test::expect_same_frames(a.frames, b.frames);
    ASSERT_EQ(a.frames.size(), 12u);
    EXPECT_GT(mean_abs_difference(a.frames[0], a.frames[10]), 0.5);
    const Replay other = replay("virtual:" + scene + "?size=160x90&seed=4", 1);
    EXPECT_GT(mean_abs_difference(a.frames[0], other.frames[0]), 0.5);
  }
}

TEST(VirtualSource, OpenSizeDrawsAtThatSize) {
  SourceOpenOptions options;
  options.size = std::pair{100, 50};
  auto source = open_ok("virtual:walker?size=640x360", options);
  ASSERT_TRUE(source);
  EXPECT_EQ(source->info().format, (FrameFormat{100, 50, ColourModel::Rgb}));
  EXPECT_EQ(take(*source, 1).frames.at(0).format, (FrameFormat{100, 50, ColourModel::Rgb}));
}

TEST(VirtualSource, NoiseIsSmooth) {
  const Frame frame = replay("virtual:noise?size=320x180", 1).frames.at(0);
  double step = 0;
  for (int y = 0; y < 180; ++y) {
    for (int x = 1; x < 320; ++x)
      step += std::abs(int{frame.planes[0].row(y)[3 * x]} - frame.planes[0].row(y)[3 * x - 3]);
  }
  EXPECT_LT(step / (180.0 * 319.0), 3.0);  // neighbours differ by little on average
}

// The walker on its still background, as a background-subtraction tracker
// sees it: the per-pixel median over far-apart frames is the background.
TEST(VirtualSource, WalkerMovesRight) {
  const Replay got = replay("virtual:walker?size=320x180&seed=5", 121);
  ASSERT_EQ(got.frames.size(), 121u);
  const std::size_t bytes = got.frames[0].planes[0].pixels.size();
  std::vector<std::uint8_t> background(bytes);
  for (std::size_t i = 0; i < bytes; ++i) {
    std::array<std::uint8_t, 5> samples{};
    for (std::size_t s = 0; s < 5; ++s) samples[s] = got.frames[s * 30].planes[0].pixels[i];
    std::nth_element(samples.begin(), samples.begin() + 2, samples.end());
    background[i] = samples[2];
  }
  double previous_x = -1;
  for (std::size_t k : {0u, 15u, 30u, 45u, 60u}) {
    const Frame& frame = got.frames[k];
    double sum_x = 0;
    double sum_y = 0;
    double count = 0;
    for (int y = 0; y < 180; ++y) {
      for (int x = 0; x < 320; ++x) {
        const std::size_t i = (static_cast<std::size_t>(y) * 320 + static_cast<std::size_t>(x)) * 3;
        int difference = 0;
        for (int c = 0; c < 3; ++c) difference += std::abs(int{frame.planes[0].pixels[i + c]} - background[i + c]);
        if (difference < 60) continue;
        sum_x += x;
        sum_y += y;
        ++count;
      }
    }
    SCOPED_TRACE("frame " + std::to_string(k));
    ASSERT_GT(count, 300);  // a figure, not a few stray pixels
    const double x = sum_x / count;
    EXPECT_GT(x, previous_x + 10);
    EXPECT_GT(sum_y / count, 60);  // standing on the floor, not flying
    previous_x = x;
  }
}

// The virtual scenes' speed is measured in bench/live_bench (BM_VirtualSource), not asserted here.

// ---- fallback ----

// Delivers `good` frames of grey 100, then fails.
class FailingSource final : public FrameSource {
 public:
  explicit FailingSource(int good) : good_(good) {
    info_.format = FrameFormat{64, 48, ColourModel::Rgb};
    info_.fps = 20;
    info_.description = "failing test source";
  }
  [[nodiscard]] const SourceInfo& info() const override { return info_; }
  Result<bool> next(Frame& frame, double& timestamp) override {
    if (index_ >= good_) return bad_input("failing test source: camera unplugged");
    frame.allocate(info_.format);
    std::fill(frame.planes[0].pixels.begin(), frame.planes[0].pixels.end(), std::uint8_t{100});
    timestamp = index_ / info_.fps;
    ++index_;
    return true;
  }

 private:
  SourceInfo info_;
  int good_;
  int index_ = 0;
};

void expect_increasing(const std::vector<double>& timestamps) {
  for (std::size_t k = 1; k < timestamps.size(); ++k) EXPECT_GT(timestamps[k], timestamps[k - 1]) << "frame " << k;
}

TEST(Fallback, ContinuesAfterThePrimaryEnds) {
  SourceOpenOptions match;
  match.size = std::pair{64, 48};
  auto primary = open_ok("virtual:shapes?frames=5&size=64x48");
  auto fallback = open_ok("virtual:noise", match);
  ASSERT_TRUE(primary && fallback);
  auto source = make_fallback_source(std::move(primary), std::move(fallback));
  EXPECT_EQ(source->info().format, (FrameFormat{64, 48, ColourModel::Rgb}));
  EXPECT_EQ(std::string(source->now_playing()), "virtual:shapes 64x48 at 30 fps");  // for the status page
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const Replay got = take(*source, 12);
  const std::string logged = testing::internal::GetCapturedStdout() + testing::internal::GetCapturedStderr();
  ASSERT_EQ(got.frames.size(), 12u);
  const Replay shapes = replay("virtual:shapes?frames=5&size=64x48");
  const Replay noise = replay("virtual:noise?size=64x48", 7);
  for (std::size_t k = 0; k < 12; ++k) {
    SCOPED_TRACE("frame " + std::to_string(k));
    test::expect_same_pixels(got.frames[k], k < 5 ? shapes.frames[k] : noise.frames[k - 5]);
  }
  expect_timestamps(got.timestamps, 30.0);  // both at 30 fps: one clock throughout
  EXPECT_NE(logged.find("source virtual:shapes 64x48 at 30 fps: ended; continuing with virtual:noise 64x48"),
            std::string::npos)
      << logged;
  EXPECT_EQ(std::count(logged.begin(), logged.end(), '\n'), 1) << logged;
  EXPECT_EQ(std::string(source->now_playing()), "virtual:noise 64x48 at 30 fps");
}

TEST(Fallback, ContinuesAfterAPrimaryError) {
  SourceOpenOptions match;
  match.size = std::pair{64, 48};
  auto fallback = open_ok("virtual:walker?fps=25", match);
  ASSERT_TRUE(fallback);
  auto source = make_fallback_source(std::make_unique<FailingSource>(3), std::move(fallback));
  testing::internal::CaptureStdout();
  const Replay got = take(*source, 8);
  const std::string logged = testing::internal::GetCapturedStdout();
  ASSERT_EQ(got.frames.size(), 8u);
  EXPECT_EQ(got.frames[2].planes[0].pixels[0], 100);
  test::expect_same_pixels(got.frames[3], replay("virtual:walker?fps=25&size=64x48", 1).frames.at(0));
  // Primary at 20 fps: 0, 0.05, 0.1; the fallback starts one primary period
  // later and then advances at its own 25 fps.
  EXPECT_DOUBLE_EQ(got.timestamps[2], 0.1);
  EXPECT_DOUBLE_EQ(got.timestamps[3], 0.15);
  EXPECT_DOUBLE_EQ(got.timestamps[4], 0.15 + 1.0 / 25);
  expect_increasing(got.timestamps);
  EXPECT_NE(logged.find("camera unplugged; continuing with virtual:walker"), std::string::npos) << logged;
}

TEST(Fallback, APrimaryThatFailsAtOnceStartsTheFallbackAtZero) {
  SourceOpenOptions match;
  match.size = std::pair{64, 48};
  auto fallback = open_ok("virtual:noise?frames=3", match);
  ASSERT_TRUE(fallback);
  auto source = make_fallback_source(std::make_unique<FailingSource>(0), std::move(fallback));
  testing::internal::CaptureStdout();
  const Replay got = take(*source, 10);
  (void)testing::internal::GetCapturedStdout();
  ASSERT_EQ(got.frames.size(), 3u);  // and then the fallback's end ends the stream
  expect_timestamps(got.timestamps, 30.0);
}

}  // namespace
}  // namespace stfx
