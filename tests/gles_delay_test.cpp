// The GLES renderer's per-pixel delay sampling (shaders/delay.frag: the time
// map and Liquid Time on the GPU) against the software renderer (the CPU
// delay sampler): the same frames pushed into both, the same delay maps
// sampled, every channel within one level and identical wherever the delay is
// a whole number of frames (w = 0). Then whole pieces through run_piece with
// the GLES renderer as the device against the CPU path. Skipped, with the
// reason, where no EGL/GLES 3 is available.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "control/config.h"
#include "control/run_loop.h"
#include "counting_new.h"
#include "gles/gles_renderer.h"
#include "io/format.h"
#include "live/clock.h"
#include "presence/scripted_presence.h"
#include "renderer_table.h"
#include "run_support.h"
#include "software/software_renderer.h"
#include "sources.h"

namespace stfx {
namespace {

// A coded frame: every channel of every pixel depends on (x, y, t), so a
// wrong frame, pixel or channel shows, and blends see the full 0..255 range.
std::vector<std::uint8_t> coded_frame(const PlaneLayout& layout, int t) {
  std::vector<std::uint8_t> frame(layout.bytes());
  for (int y = 0; y < layout.height; ++y) {
    for (int x = 0; x < layout.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        const unsigned h =
            static_cast<unsigned>(x * 73 + y * 151 + t * 211 + c * 97) ^ static_cast<unsigned>((x * y + 5 * t) * 13);
        frame[(static_cast<std::size_t>(y) * layout.width + x) * 3 + c] = static_cast<std::uint8_t>(h & 0xFFu);
      }
    }
  }
  return frame;
}

// The CPU's fixed-point delay (delay_sampler.cpp's fixed_delays) of one pixel.
std::int32_t cpu_fixed(float map, float scale, float offset, int max_age) {
  const float top = static_cast<float>(max_age) * 256.0f;
  float d = (map * scale + offset) * 256.0f + 0.5f;
  d = d > 0.5f ? d : 0.0f;
  d = d < top ? d : top;
  return static_cast<std::int32_t>(d);
}

struct Totals {
  int cases = 0;
  int max_diff = 0;
  std::size_t differing_pixels = 0;
  std::size_t pixels = 0;
};

Totals g_totals;  // over the whole binary, printed at the end

class GlesDelayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto gles = open_gles_renderer();
    if (!gles) GTEST_SKIP() << "no GLES renderer here: " << gles.error().message;
    gpu_ = std::move(gles.value());
    cpu_ = make_software_renderer();
  }

  static void TearDownTestSuite() {
    if (g_totals.cases == 0) return;
    std::printf("[ measure  ] %d delay cases, %zu pixels: max |diff| %d, %zu pixels differ\n", g_totals.cases,
                g_totals.pixels, g_totals.max_diff, g_totals.differing_pixels);
  }

  void allocate(const PlaneLayout& layout, int capacity) {
    layout_ = layout;
    capacity_ = capacity;
    auto a = cpu_->allocate(layout, capacity);
    ASSERT_TRUE(a) << a.error().message;
    auto b = gpu_->allocate(layout, capacity);
    ASSERT_TRUE(b) << b.error().message;
  }

  void push(const std::uint8_t* pixels) {
    auto a = cpu_->push(pixels);
    ASSERT_TRUE(a) << a.error().message;
    auto b = gpu_->push(pixels);
    ASSERT_TRUE(b) << b.error().message;
    ASSERT_EQ(cpu_->depth(), gpu_->depth());
  }

  [[nodiscard]] std::vector<float> constant(float value) const { return std::vector<float>(pixels(), value); }

  // 0 at the left edge, 1 at the right.
  [[nodiscard]] std::vector<float> ramp() const {
    std::vector<float> map(pixels());
    for (int y = 0; y < layout_.height; ++y) {
      for (int x = 0; x < layout_.width; ++x) {
        map[index(x, y)] = static_cast<float>(x) / static_cast<float>(std::max(1, layout_.width - 1));
      }
    }
    return map;
  }

  // 0 at the centre, 1 at the corners.
  [[nodiscard]] std::vector<float> radial() const {
    std::vector<float> map(pixels());
    const double cx = (layout_.width - 1) / 2.0;
    const double cy = (layout_.height - 1) / 2.0;
    const double corner = std::hypot(cx, cy);
    for (int y = 0; y < layout_.height; ++y) {
      for (int x = 0; x < layout_.width; ++x) {
        map[index(x, y)] = static_cast<float>(std::hypot(x - cx, y - cy) / corner);
      }
    }
    return map;
  }

  // Uniform in [low, high]; with `specials`, every 7th entry NaN, +-inf,
  // negative or huge.
  [[nodiscard]] std::vector<float> noise(unsigned seed, float low, float high, bool specials = false) const {
    std::mt19937 random(seed);
    std::uniform_real_distribution<float> value(low, high);
    std::vector<float> map(pixels());
    const float odd[] = {std::numeric_limits<float>::quiet_NaN(),
                         -std::numeric_limits<float>::infinity(),
                         std::numeric_limits<float>::infinity(),
                         -0.0f,
                         -1.0f,
                         -1e-7f,
                         1e30f,
                         -1e30f};
    for (std::size_t i = 0; i < map.size(); ++i) {
      map[i] = specials && i % 7 == 3 ? odd[(i / 7) % std::size(odd)] : value(random);
    }
    return map;
  }

  // Both renderers on one map: within one level everywhere, identical where
  // the CPU's fixed-point delay has no fraction. Returns the max difference.
  int check(const std::string& name, const std::vector<float>& map, float scale = 1.0f, float offset = 0.0f,
            int shutter = 1) {
    SCOPED_TRACE(name + " (scale " + std::to_string(scale) + ", offset " + std::to_string(offset) + ", shutter " +
                 std::to_string(shutter) + ", " + std::to_string(gpu_->depth()) + " of " + std::to_string(capacity_) +
                 " frames held)");
    DelayRequest request;
    request.map = map.data();
    request.scale = scale;
    request.offset = offset;
    request.shutter = shutter;
    Image expected;
    expected.allocate(layout_);
    Image got;
    got.allocate(layout_);
    std::fill(got.pixels.begin(), got.pixels.end(), std::uint8_t{77});
    auto a = cpu_->sample_delays(request, expected);
    EXPECT_TRUE(a) << a.error().message;
    auto b = gpu_->sample_delays(request, got);
    EXPECT_TRUE(b) << b.error().message;
    if (!a || !b) return 256;
    int max_diff = 0;
    std::size_t differing = 0;
    std::size_t inexact = 0;  // differing pixels whose delay is a whole frame
    for (int y = 0; y < layout_.height; ++y) {
      for (int x = 0; x < layout_.width; ++x) {
        const std::size_t p = index(x, y);
        const bool whole = (cpu_fixed(map[p], scale, offset, capacity_ - 1) & 255) == 0;
        int pixel_diff = 0;
        for (std::size_t c = 0; c < 3; ++c) {
          pixel_diff = std::max(pixel_diff, std::abs(int{expected.pixels[3 * p + c]} - int{got.pixels[3 * p + c]}));
        }
        if (pixel_diff == 0) continue;
        ++differing;
        if (whole) ++inexact;
        if (max_diff <= 1 && (pixel_diff > 1 || whole)) {
          ADD_FAILURE() << "first bad pixel (" << x << ", " << y << "): map " << map[p] << ", diff " << pixel_diff
                        << (whole ? " at a whole-frame delay" : "");
        }
        max_diff = std::max(max_diff, pixel_diff);
      }
    }
    EXPECT_LE(max_diff, 1);
    EXPECT_EQ(inexact, 0U) << "pixels at whole-frame delays that differ";
    ++g_totals.cases;
    g_totals.max_diff = std::max(g_totals.max_diff, max_diff);
    g_totals.differing_pixels += differing;
    g_totals.pixels += pixels();
    return max_diff;
  }

  // Everything the brief lists, at the renderers' current fill.
  void check_all_maps() {
    const auto top = static_cast<float>(capacity_ - 1);
    for (const int shutter : {1, 3, 8}) {
      for (const float d : {0.0f, 1.0f, 2.5f, top, top + 0.5f, top + 7.0f, 1e9f, -3.0f, 0.001f, 0.999f}) {
        check("constant " + std::to_string(d), constant(d), 1.0f, 0.0f, shutter);
      }
      check("constant NaN", constant(std::numeric_limits<float>::quiet_NaN()), 1.0f, 0.0f, shutter);
      check("ramp", ramp(), top, 0.0f, shutter);
      check("ramp, scale and offset", ramp(), 7.3f, 1.25f, shutter);
      check("ramp, negative scale", ramp(), -2.0f, 10.0f, shutter);
      check("ramp beyond the buffer", ramp(), 3.0f * top, -4.0f, shutter);
      check("radial", radial(), top, 0.0f, shutter);
      check("radial inverted", radial(), -top, top, shutter);
      check("noise", noise(7, 0.0f, top), 1.0f, 0.0f, shutter);
      check("noise, scale and offset", noise(8, -1.0f, 1.0f), top * 0.6f, top * 0.5f, shutter);
      check("NaN, infinities, negatives", noise(9, -2.0f, top + 2.0f, true), 1.0f, 0.0f, shutter);
      check("NaN, scaled", noise(10, -1.0f, 1.0f, true), 5.5f, 2.0f, shutter);
    }
    check("radial, shutter 64", radial(), top, 0.0f, 64);
  }

  [[nodiscard]] std::size_t pixels() const { return static_cast<std::size_t>(layout_.width) * layout_.height; }
  [[nodiscard]] std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * layout_.width + static_cast<std::size_t>(x);
  }

  std::unique_ptr<Renderer> gpu_;
  std::unique_ptr<Renderer> cpu_;
  PlaneLayout layout_;
  int capacity_ = 0;
};

TEST_F(GlesDelayTest, MatchesSoftwareWhileFillingAndAfterWrapping) {
  allocate({67, 45, 3}, 16);
  for (int t = 0; t < 16 * 2 + 3; ++t) {
    push(coded_frame(layout_, t).data());
    if (t == 0 || t == 4 || t == 15 || t == 16 + 3 || t == 16 * 2 + 2) {
      SCOPED_TRACE("after " + std::to_string(t + 1) + " pushes");
      check_all_maps();
    }
  }
}

TEST_F(GlesDelayTest, MatchesSoftwareWithOneFrameOfCapacity) {
  allocate({31, 17, 3}, 1);
  for (int t = 0; t < 3; ++t) {
    push(coded_frame(layout_, t).data());
    check("ramp", ramp(), 5.0f, 0.0f, 1);
    check("noise", noise(3, -1.0f, 3.0f, true), 1.0f, 0.0f, 3);
  }
}

TEST_F(GlesDelayTest, MatchesSoftwareOnARealClip) {
  auto reader = open_reader(STFX_SOURCE_DIR "/tests/data/media/car-detection.mp4", {});
  ASSERT_TRUE(reader) << reader.error().message;
  const FrameFormat format = (*reader)->info().format;
  ASSERT_EQ(format.model, ColourModel::Rgb);
  allocate(format.plane(0), 24);
  Frame frame;
  frame.allocate(format);
  for (int t = 0; t < 30; ++t) {
    auto got = (*reader)->read(frame);
    ASSERT_TRUE(got && *got) << "frame " << t;
    push(frame.planes[0].pixels.data());
    if (t != 11 && t != 29) continue;  // still filling, then wrapped
    SCOPED_TRACE("car-detection.mp4 after " + std::to_string(t + 1) + " frames");
    const auto top = static_cast<float>(capacity_ - 1);
    for (const int shutter : {1, 3, 8}) {
      check("constant 0", constant(0.0f), 1.0f, 0.0f, shutter);
      check("constant 2.5", constant(2.5f), 1.0f, 0.0f, shutter);
      check("constant beyond", constant(top + 3.0f), 1.0f, 0.0f, shutter);
      check("ramp", ramp(), top, 0.0f, shutter);
      check("radial", radial(), top, 0.0f, shutter);
      check("noise with NaN", noise(11, -1.0f, top + 1.0f, true), 1.0f, 0.0f, shutter);
    }
  }
}

// A whole-frame delay copies the frame itself: the GPU's output of a constant
// integer delay is the frame pushed that many frames ago, bit for bit.
TEST_F(GlesDelayTest, WholeFrameDelaysAreTheFramesThemselves) {
  allocate({40, 24, 3}, 8);
  std::vector<std::vector<std::uint8_t>> frames;
  for (int t = 0; t < 13; ++t) {
    frames.push_back(coded_frame(layout_, t));
    push(frames.back().data());
  }
  for (int age = 0; age < 12; ++age) {
    DelayRequest request;
    const auto map = constant(static_cast<float>(age));
    request.map = map.data();
    Image out;
    out.allocate(layout_);
    auto got = gpu_->sample_delays(request, out);
    ASSERT_TRUE(got) << got.error().message;
    EXPECT_EQ(out.pixels, frames[static_cast<std::size_t>(12 - std::min(age, 7))]) << "age " << age;
  }
}

TEST_F(GlesDelayTest, RefusesWhatItCannotSample) {
  const auto one_line = [](const Result<void>& r) {
    return !r && !r.error().message.empty() && r.error().message.find('\n') == std::string::npos;
  };
  allocate({16, 8, 3}, 4);
  std::vector<float> map(std::size_t{16} * 8, 0.0f);
  DelayRequest request;
  request.map = map.data();
  Image out;
  out.allocate({16, 8, 3});
  const auto before = gpu_->sample_delays(request, out);
  EXPECT_TRUE(one_line(before)) << "before the first push";
  push(coded_frame(layout_, 0).data());
  EXPECT_TRUE(gpu_->sample_delays(request, out));
  Image wrong_size;
  wrong_size.allocate({15, 8, 3});
  const auto sized = gpu_->sample_delays(request, wrong_size);
  EXPECT_TRUE(one_line(sized));
  if (!sized) {
    EXPECT_NE(sized.error().message.find("15x8"), std::string::npos) << sized.error().message;
  }
  request.shutter = 65;
  EXPECT_TRUE(one_line(gpu_->sample_delays(request, out)));
  request.shutter = 0;
  EXPECT_TRUE(one_line(gpu_->sample_delays(request, out)));
  request.shutter = 1;
  request.map = nullptr;
  EXPECT_TRUE(one_line(gpu_->sample_delays(request, out)));
  auto grey = gpu_->allocate({16, 8, 1}, 4);
  ASSERT_TRUE(grey) << grey.error().message;
  std::vector<std::uint8_t> frame(std::size_t{16} * 8, 9);
  ASSERT_TRUE(gpu_->push(frame.data()));
  request.map = map.data();
  Image grey_out;
  grey_out.allocate({16, 8, 1});
  EXPECT_TRUE(one_line(gpu_->sample_delays(request, grey_out)));
}

// After the first call at a size, sampling allocates nothing on the heap.
TEST_F(GlesDelayTest, AllocatesNothingPerCall) {
  allocate({48, 32, 3}, 8);
  for (int t = 0; t < 10; ++t) push(coded_frame(layout_, t).data());
  auto map = noise(5, 0.0f, 7.0f);
  DelayRequest request;
  request.map = map.data();
  request.shutter = 3;
  Image out;
  out.allocate(layout_);
  ASSERT_TRUE(gpu_->sample_delays(request, out));
  std::vector<std::vector<std::uint8_t>> frames;
  frames.reserve(20);
  for (int k = 0; k < 20; ++k) frames.push_back(coded_frame(layout_, k));
  const long before = g_allocations.load();
  for (int k = 0; k < 20; ++k) {
    map[static_cast<std::size_t>(k)] += 0.5f;  // Liquid Time: a new map every frame
    auto got = gpu_->sample_delays(request, out);
    ASSERT_TRUE(got) << got.error().message;
    ASSERT_TRUE(gpu_->push(frames[static_cast<std::size_t>(k)].data()));
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

// ---- whole pieces: run_piece on the GLES renderer against the software one ---

std::vector<std::vector<std::uint8_t>> run(const std::string& toml, Renderer& renderer, int frames = 60) {
  auto config = parse_config(toml, "piece.toml");
  EXPECT_TRUE(config) << config.error().message;
  if (!config) return {};
  auto source = open_source("virtual:shapes?size=96x64&fps=30");
  EXPECT_TRUE(source);
  if (!source) return {};
  test::CopySink sink;
  VirtualClock clock;
  RunOptions options;
  options.max_frames = frames;
  options.watch_config = false;
  options.quiet = true;
  options.renderer = &renderer;
  auto stats = run_piece(
      *config, *source.value(), sink, clock,
      [](const Config& c) -> Result<std::unique_ptr<PresenceProvider>> {
        if (c.presence.mode == PresenceMode::Script) return make_scripted_presence(c.presence.script);
        return std::unique_ptr<PresenceProvider>(std::make_unique<NoPresence>());
      },
      options);
  EXPECT_TRUE(stats) << stats.error().message;
  return sink.frames;
}

void expect_gles_piece_matches_cpu(const std::string& toml) {
  auto gles = open_gles_renderer();
  if (!gles) GTEST_SKIP() << "no GLES renderer here: " << gles.error().message;
  SoftwareRenderer software;
  const auto cpu = run(toml, software);
  const auto gpu = run(toml, *gles.value());
  ASSERT_EQ(cpu.size(), 60U);
  ASSERT_EQ(gpu.size(), cpu.size());
  int max_diff = 0;
  std::size_t differing = 0;
  std::size_t identical_frames = 0;
  for (std::size_t f = 0; f < cpu.size(); ++f) {
    ASSERT_EQ(gpu[f].size(), cpu[f].size()) << "frame " << f;
    bool same = true;
    for (std::size_t i = 0; i < cpu[f].size(); ++i) {
      const int d = std::abs(int{cpu[f][i]} - int{gpu[f][i]});
      if (d == 0) continue;
      same = false;
      ++differing;
      max_diff = std::max(max_diff, d);
    }
    if (same) ++identical_frames;
  }
  std::printf("[ measure  ] piece: max |diff| %d, %zu channel values differ, %zu of %zu frames identical\n", max_diff,
              differing, identical_frames, cpu.size());
  EXPECT_LE(max_diff, 1);
}

TEST(GlesDelayPiece, TimeMapMatchesTheCpuPath) {
  expect_gles_piece_matches_cpu(R"(
[buffer]
frames = 30
[[scene]]
effect = "time-map"
[scene.time_map]
generator = "radial"
shutter = 3
)");
}

TEST(GlesDelayPiece, LiquidTimeWithAScriptedVisitorMatchesTheCpuPath) {
  expect_gles_piece_matches_cpu(R"(
[buffer]
frames = 30
[presence]
mode = "script"
[[presence.script]]
keys = [[0, 0.1, 0.5], [1, 0.9, 0.4], [2, 0.5, 0.8]]
[[scene]]
effect = "liquid-time"
[scene.liquid]
depth = 25
radius = 0.3
attack = 0.1
shutter = 2
)");
}

}  // namespace
}  // namespace stfx
