// The GLES renderer against the software one (the reference): the same frames
// pushed into both, the same planes resampled, nearest bit-identical, linear
// bit-identical where the CPU's kernels run and within one level at the
// borders, background identical. Skipped, with the reason, where no
// EGL/GLES 3 is available.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "frame_helpers.h"
#include "geometry/plane.h"
#include "gles/gles_renderer.h"
#include "io/format.h"
#include "renderer_table.h"
#include "software/software_renderer.h"

namespace stfx {
namespace {

constexpr double kTolerance = 7.62939453125e-06;  // 2^-17, the resampler's border tolerance

// A deterministic, non-separable pattern: any wrong voxel, channel or time
// slice shows, and interpolation sees the full 0..255 range.
std::vector<std::uint8_t> pattern(const PlaneLayout& layout, int t) {
  std::vector<std::uint8_t> frame(layout.bytes());
  for (int y = 0; y < layout.height; ++y) {
    for (int x = 0; x < layout.width; ++x) {
      for (int c = 0; c < layout.channels; ++c) {
        const unsigned h =
            static_cast<unsigned>(x * 73 + y * 151 + t * 211 + c * 97) ^ static_cast<unsigned>((x * y + 5 * t) * 13);
        frame[(static_cast<std::size_t>(y) * layout.width + x) * layout.channels + c] =
            static_cast<std::uint8_t>(h & 0xFFu);
      }
    }
  }
  return frame;
}

struct Case {
  std::string name;
  Plane plane;
  int width;
  int height;
};

// The planes every volume is checked on (W x H x D volume).
std::vector<Case> planes_for(int w, int h, int d) {
  const double half = 0.5;
  const double tiny = std::ldexp(1.0, -18);   // inside the 2^-17 tolerance
  const double small = std::ldexp(1.0, -16);  // outside it
  const double c = std::cos(0.3);
  const double s = std::sin(0.3);
  return {
      {"frame t=12", plane_from_axes({-half, -half, 12}, {1, 0, 0}, {0, 1, 0}), w, h},
      {"frame t=12.37", plane_from_axes({-half, -half, 12.37}, {1, 0, 0}, {0, 1, 0}), w, h},
      {"zoomed, t on a tie", plane_from_axes({-half, -half, 7.5}, {0.75, 0, 0}, {0, 0.75, 0}), w + 9, h + 7},
      {"oblique", plane_from_axes({3.3, -2.1, 1.7}, {0.9, 0.1, 0.13}, {-0.05, 0.95, 0.21}), w, h},
      {"rotated in x-t", plane_from_axes({-4.2, -half, d * 0.2}, {c, 0, 0.6 * s}, {0.01, 1, 0.02}), w, h},
      {"x-t cross-section", plane_from_axes({-half, h * 0.42, -half}, {1, 0, 0}, {0, 0, 1}), w, d},
      {"y-t cross-section", plane_from_axes({w * 0.61, -half, -half}, {0, 0, 1}, {0, 1, 0}), d, h},
      {"partly outside", plane_from_axes({-10.25, -6.5, -3.0}, {1.3, 0, 0.05}, {0, 1.3, 0.07}), w, h},
      {"border -0.5+2^-18", plane_from_axes({-1 + tiny, -half, 3}, {1, 0, 0}, {0, 1, 0}), w + 1, h},
      {"border -0.5-2^-18", plane_from_axes({-1 - tiny, -half, 3}, {1, 0, 0}, {0, 1, 0}), w + 1, h},
      {"border +2^-16", plane_from_axes({-1 + small, -half, 3}, {1, 0, 0}, {0, 1, 0}), w + 1, h},
      {"border -2^-16", plane_from_axes({-1 - small, -half - small, 3}, {1, 0, 0}, {0, 1, 0}), w + 1, h + 1},
      {"all outside", plane_from_axes({1000, 0, 0}, {1, 0, 0}, {0, 1, 0}), 16, 8},
  };
}

// Clearly outside by the resampler's rule (a hair beyond the tolerance, so
// the test's own rounding cannot disagree with either renderer).
bool clearly_outside(const glm::dvec3& p, int w, int h, int d) {
  const double m = 0.5 + kTolerance + 1e-9;
  return p.x < -m || p.y < -m || p.z < -m || p.x > w - 1 + m || p.y > h - 1 + m || p.z > d - 1 + m;
}

class GlesRendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto gles = open_gles_renderer();
    if (!gles) GTEST_SKIP() << "no GLES renderer here: " << gles.error().message;
    gpu_ = std::move(gles.value());
    cpu_ = make_software_renderer();
  }

  void allocate(const PlaneLayout& layout, int capacity) {
    layout_ = layout;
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

  Image render(Renderer& renderer, const Case& c, const SampleSettings& settings) {
    Image out;
    out.allocate({c.width, c.height, layout_.channels});
    auto done = renderer.resample(c.plane, settings, out);
    EXPECT_TRUE(done) << renderer.name() << ": " << done.error().message;
    return out;
  }

  // Both renderers on one plane: nearest identical, linear within 1,
  // background identical. Returns the linear pixels that differ.
  std::size_t expect_match(const Case& c, Interpolation interpolation) {
    SCOPED_TRACE(c.name + (interpolation == Interpolation::Nearest  ? ", nearest"
                           : interpolation == Interpolation::Linear ? ", linear"
                                                                    : ", cubic"));
    SampleSettings settings;
    settings.interpolation = interpolation;
    settings.background = {17, 34, 51, 68};
    const Image want = render(*cpu_, c, settings);
    const Image got = render(*gpu_, c, settings);
    if (want.pixels.size() != got.pixels.size()) {
      ADD_FAILURE() << "sizes differ";
      return 0;
    }
    const int channels = layout_.channels;
    const int depth = cpu_->capacity();  // the ring's t extent, filled or not
    int max_diff = 0;
    std::size_t differing = 0;
    std::size_t kernel_differing = 0;  // in the part the CPU's fixed-point kernels take
    std::size_t background_wrong = 0;
    for (int j = 0; j < c.height; ++j) {
      const RowSpan span = row_span(layout_.width, layout_.height, depth, channels, interpolation,
                                    sample_point(c.plane, 0, j), c.plane.u, c.width);
      for (int i = 0; i < c.width; ++i) {
        const bool outside = clearly_outside(sample_point(c.plane, i, j), layout_.width, layout_.height, depth);
        for (int k = 0; k < channels; ++k) {
          const std::size_t at = (static_cast<std::size_t>(j) * c.width + i) * channels + k;
          const int diff = std::abs(int{want.pixels[at]} - int{got.pixels[at]});
          max_diff = std::max(max_diff, diff);
          differing += diff != 0 ? 1 : 0;
          kernel_differing += diff != 0 && i >= span.a && i <= span.b ? 1 : 0;
          if (outside && (got.pixels[at] != settings.background[k] || want.pixels[at] != settings.background[k])) {
            ++background_wrong;
          }
        }
      }
    }
    EXPECT_EQ(background_wrong, 0U);
    if (interpolation == Interpolation::Nearest) {
      EXPECT_EQ(max_diff, 0) << differing << " channel values differ";
    } else {
      EXPECT_LE(max_diff, 1) << differing << " channel values differ";
    }
    if (interpolation == Interpolation::Linear) {
      // The kernel part is the CPU kernels' integer blend, exactly; only the
      // border parts blend in float.
      EXPECT_EQ(kernel_differing, 0U) << "of " << differing << " differing channel values";
    }
    return differing;
  }

  void expect_all_planes_match() {
    for (const Case& c : planes_for(layout_.width, layout_.height, cpu_->depth())) {
      expect_match(c, Interpolation::Nearest);
      expect_match(c, Interpolation::Linear);
    }
  }

  std::unique_ptr<Renderer> cpu_;
  std::unique_ptr<Renderer> gpu_;
  PlaneLayout layout_;
};

TEST_F(GlesRendererTest, MatchesSoftwareOnSyntheticVolumes) {
  for (const int channels : {3, 1, 4, 2}) {
    SCOPED_TRACE(std::to_string(channels) + " channels");
    allocate({64, 48, channels}, 40);
    for (int t = 0; t < 40; ++t) push(pattern(layout_, t).data());
    expect_all_planes_match();
  }
}

TEST_F(GlesRendererTest, MatchesSoftwareOnARealClip) {
  auto reader = open_reader(STFX_SOURCE_DIR "/tests/data/media/car-detection.mp4", {});
  ASSERT_TRUE(reader) << reader.error().message;
  const FrameFormat format = (*reader)->info().format;
  ASSERT_EQ(format.model, ColourModel::Rgb);
  allocate(format.plane(0), 40);
  Frame frame;
  frame.allocate(format);
  for (int t = 0; t < 40; ++t) {
    auto got = (*reader)->read(frame);
    ASSERT_TRUE(got && *got) << "frame " << t;
    push(frame.planes[0].pixels.data());
  }
  expect_all_planes_match();
}

// Arbitrary planes (seeded): steps that are not dyadic put samples within
// 1e-7 voxel of voxel boundaries, where only following the CPU's own plan
// (border in double, interior in 32.32 from its start) stays bit-identical.
TEST_F(GlesRendererTest, MatchesSoftwareOnRandomPlanes) {
  allocate({64, 48, 3}, 40);
  for (int t = 0; t < 40; ++t) push(pattern(layout_, t).data());
  std::mt19937 random(20240611);
  std::uniform_real_distribution<double> origin(-8.0, 40.0);
  std::uniform_real_distribution<double> step(-1.5, 1.5);
  std::size_t linear_differing = 0;
  for (int k = 0; k < 40; ++k) {
    const Case c{"random plane " + std::to_string(k),
                 plane_from_axes({origin(random), origin(random), origin(random) * 0.5},
                                 {step(random), step(random), step(random) * 0.3},
                                 {step(random), step(random), step(random) * 0.3}),
                 80, 60};
    expect_match(c, Interpolation::Nearest);
    linear_differing += expect_match(c, Interpolation::Linear);
  }
  std::printf("[ measure  ] 40 random planes: linear differs in %zu of %d channel values\n", linear_differing,
              40 * 80 * 60 * 3);
}

// Both are rings: after more pushes than capacity they hold the same newest
// frames in the same time order.
TEST_F(GlesRendererTest, RingMatchesSoftwareAfterWrapping) {
  allocate({40, 30, 3}, 16);
  for (int t = 0; t < 41; ++t) {
    push(pattern(layout_, t).data());
    if (t == 9 || t == 15 || t == 16 || t == 23 || t == 40) {
      SCOPED_TRACE("after " + std::to_string(t + 1) + " pushes");
      EXPECT_EQ(gpu_->depth(), std::min(t + 1, 16));
      const auto cases = planes_for(layout_.width, layout_.height, gpu_->depth());
      for (const Case& c : {cases[0], cases[3], cases[5]}) {
        expect_match(c, Interpolation::Nearest);
        expect_match(c, Interpolation::Linear);
      }
    }
  }
}

// Every time slice held, oldest first, by frame-parallel nearest planes
// (exact voxels): the newest is at t = capacity - 1 whether the ring is full or not.
std::vector<std::vector<std::uint8_t>> slices(Renderer& renderer, const PlaneLayout& layout) {
  std::vector<std::vector<std::uint8_t>> result;
  SampleSettings settings;
  settings.interpolation = Interpolation::Nearest;
  for (int t = renderer.capacity() - renderer.depth(); t < renderer.capacity(); ++t) {
    Image out;
    out.allocate(layout);
    auto done = renderer.resample(plane_from_axes({-0.5, -0.5, t}, {1, 0, 0}, {0, 1, 0}), settings, out);
    EXPECT_TRUE(done) << done.error().message;
    result.push_back(out.pixels);
  }
  return result;
}

TEST_F(GlesRendererTest, OnePushUpdatesOneTimeSlice) {
  allocate({32, 24, 3}, 6);
  for (int t = 0; t < 4; ++t) push(pattern(layout_, t).data());
  const auto before = slices(*gpu_, layout_);
  ASSERT_EQ(before.size(), 4U);
  for (int t = 0; t < 4; ++t) EXPECT_EQ(before[t], pattern(layout_, t)) << "slice " << t;
  // While it fills, t below capacity - held reads the oldest frame held (as
  // the CPU's rolling buffer does), never an unwritten layer.
  {
    SampleSettings nearest;
    nearest.interpolation = Interpolation::Nearest;
    for (Renderer* renderer : {static_cast<Renderer*>(gpu_.get()), static_cast<Renderer*>(cpu_.get())}) {
      Image below;
      below.allocate(layout_);
      ASSERT_TRUE(renderer->resample(plane_from_axes({-0.5, -0.5, 0}, {1, 0, 0}, {0, 1, 0}), nearest, below));
      EXPECT_EQ(below.pixels, pattern(layout_, 0)) << renderer->name();
    }
  }

  // Growing: the old slices stay, the new frame is the newest.
  const std::vector<std::uint8_t> distinct(layout_.bytes(), 201);
  push(distinct.data());
  const auto grown = slices(*gpu_, layout_);
  ASSERT_EQ(grown.size(), 5U);
  for (int t = 0; t < 4; ++t) EXPECT_EQ(grown[t], before[t]) << "slice " << t << " changed";
  EXPECT_EQ(grown[4], distinct);

  // Full: one more push replaces only the oldest slot; time order shifts by one.
  push(pattern(layout_, 50).data());
  push(distinct.data());
  const auto wrapped = slices(*gpu_, layout_);
  ASSERT_EQ(wrapped.size(), 6U);
  for (int t = 0; t < 4; ++t) EXPECT_EQ(wrapped[t], grown[t + 1]) << "slice " << t;
  EXPECT_EQ(wrapped[4], pattern(layout_, 50));
  EXPECT_EQ(wrapped[5], distinct);
}

TEST_F(GlesRendererTest, TooBigVolumeNamesTheLimit) {
  auto layers = gpu_->allocate({64, 48, 3}, 1 << 20);
  ASSERT_FALSE(layers);
  EXPECT_NE(layers.error().message.find("GL_MAX_ARRAY_TEXTURE_LAYERS"), std::string::npos) << layers.error().message;
  auto size = gpu_->allocate({1 << 20, 4, 3}, 2);
  ASSERT_FALSE(size);
  EXPECT_NE(size.error().message.find("GL_MAX_TEXTURE_SIZE"), std::string::npos) << size.error().message;
}

// Cubic (64 taps in the shader, the CPU's weights per part of the row):
// within one level of the software renderer everywhere, background identical.
TEST_F(GlesRendererTest, CubicMatchesSoftwareWithinOne) {
  std::size_t differing = 0;
  std::size_t values = 0;
  for (const int channels : {3, 1, 4, 2}) {
    SCOPED_TRACE(std::to_string(channels) + " channels");
    allocate({64, 48, channels}, 40);
    for (int t = 0; t < 40; ++t) push(pattern(layout_, t).data());
    for (const Case& c : planes_for(layout_.width, layout_.height, cpu_->depth())) {
      differing += expect_match(c, Interpolation::Cubic);
      values += static_cast<std::size_t>(c.width) * c.height * channels;
    }
  }
  // A wrapped ring, random planes.
  allocate({64, 48, 3}, 16);
  for (int t = 0; t < 37; ++t) push(pattern(layout_, t).data());
  std::mt19937 random(7);
  std::uniform_real_distribution<double> origin(-8.0, 40.0);
  std::uniform_real_distribution<double> step(-1.5, 1.5);
  for (int k = 0; k < 20; ++k) {
    const Case c{"random plane " + std::to_string(k),
                 plane_from_axes({origin(random), origin(random), origin(random) * 0.3},
                                 {step(random), step(random), step(random) * 0.2},
                                 {step(random), step(random), step(random) * 0.2}),
                 80, 60};
    differing += expect_match(c, Interpolation::Cubic);
    values += 80 * 60 * 3;
  }
  std::printf("[ measure  ] cubic: %zu of %zu channel values differ (by one)\n", differing, values);
}

TEST_F(GlesRendererTest, CubicMatchesSoftwareOnARealClip) {
  auto reader = open_reader(STFX_SOURCE_DIR "/tests/data/media/car-detection.mp4", {});
  ASSERT_TRUE(reader) << reader.error().message;
  const FrameFormat format = (*reader)->info().format;
  allocate(format.plane(0), 12);
  Frame frame;
  frame.allocate(format);
  for (int t = 0; t < 12; ++t) {
    auto got = (*reader)->read(frame);
    ASSERT_TRUE(got && *got) << "frame " << t;
    push(frame.planes[0].pixels.data());
  }
  const auto cases = planes_for(layout_.width, layout_.height, cpu_->depth());
  std::size_t differing = 0;
  for (const Case& c : {cases[1], cases[3], cases[4], cases[5], cases[7]}) {
    differing += expect_match(c, Interpolation::Cubic);
  }
  std::printf("[ measure  ] cubic on the clip: %zu channel values differ (by one)\n", differing);
}

TEST_F(GlesRendererTest, EmptyVolumeIsBackgroundAndPushNeedsAllocate) {
  EXPECT_FALSE(gpu_->push(nullptr));
  allocate({16, 16, 3}, 4);
  SampleSettings settings;
  settings.background = {9, 8, 7, 0};
  Image out;
  out.allocate(layout_);
  ASSERT_TRUE(gpu_->resample(plane_from_axes({-0.5, -0.5, 0}, {1, 0, 0}, {0, 1, 0}), settings, out));
  for (std::size_t p = 0; p < out.pixels.size(); ++p) ASSERT_EQ(out.pixels[p], settings.background[p % 3]);
}

double median_ms(const std::function<void()>& run, int runs) {
  std::vector<double> ms;
  for (int r = 0; r < runs; ++r) {
    const auto start = std::chrono::steady_clock::now();
    run();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

// HD volumes: float would drift here (x ~ 1280, t ~ 256); the 32.32 walk
// must not. Also reports the time of one 1280x720 resample on each backend.
TEST_F(GlesRendererTest, HdVolumesMatchAndAreTimed) {
  for (const int frames : {64, 256}) {
    SCOPED_TRACE(std::to_string(frames) + " frames");
    allocate({1280, 720, 3}, frames);
    for (int t = 0; t < frames; ++t) push(pattern(layout_, t).data());
    const std::vector<Case> cases = {
        {"frame t=20.4", plane_from_axes({-0.5, -0.5, 20.4}, {1, 0, 0}, {0, 1, 0}), 1280, 720},
        {"oblique through all t",
         plane_from_axes({-0.5, -0.5, -0.5}, {1, 0.001, frames / 2560.0}, {-0.002, 1, frames / 1440.0}), 1280, 720},
        {"x-t", plane_from_axes({-0.5, 333.3, -0.5}, {1, 0, 0}, {0, 0, frames / 720.0}), 1280, 720},
    };
    for (const Case& c : cases) {
      expect_match(c, Interpolation::Nearest);
      const std::size_t differing = expect_match(c, Interpolation::Linear);
      std::printf("[ measure  ] %d frames, %s: linear differs in %zu of %d channel values\n", frames, c.name.c_str(),
                  differing, 1280 * 720 * 3);
    }
    if (frames != 64) continue;
    Image out;
    out.allocate({1280, 720, 3});
    for (const Case& c : cases) {
      for (const Interpolation interpolation : {Interpolation::Nearest, Interpolation::Linear}) {
        SampleSettings settings;
        settings.interpolation = interpolation;
        const auto time = [&](Renderer& r) {
          return median_ms([&] { EXPECT_TRUE(r.resample(c.plane, settings, out)); }, 5);
        };
        const double gles_ms = time(*gpu_);
        const double cpu1_ms = time(*cpu_);
        settings.threads = 2;
        const double cpu2_ms = time(*cpu_);
        std::printf(
            "[ measure  ] 1280x720 from 1280x720x64 RGB, %s, %s: gles %.1f ms, software %.1f ms (1 thread), "
            "%.1f ms (2 threads)\n",
            c.name.c_str(), interpolation == Interpolation::Nearest ? "nearest" : "linear", gles_ms, cpu1_ms, cpu2_ms);
      }
    }
  }
}

}  // namespace
}  // namespace stfx
