// Volume views on the GLES renderer (shaders/view.frag) against the software
// ray caster (the reference) given the same pushes: every mode, thresholds,
// colour, transfer functions, oblique and perspective cameras within 35 dB
// PSNR on real footage and synthetic volumes; the default orthographic MIP
// exactly the per-pixel maximum over the frames; a threshold-min view never
// showing a voxel below it; a wrapped ring viewed in time order. Skipped, with
// the reason, where no EGL/GLES 3 is available.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/memory_budget.h"
#include "geometry/plane.h"
#include "gles/gles_renderer.h"
#include "io/format.h"
#include "io/load.h"
#include "renderer_table.h"
#include "software/software_renderer.h"
#include "test_support.h"
#include "view/view.h"
#include "voxel_volumes.h"

namespace stfx {
namespace {

constexpr double kMinPsnr = 35.0;

// A volume as the frames pushed into a renderer, oldest first.
struct Frames {
  PlaneLayout layout;
  std::vector<std::vector<std::uint8_t>> frames;
};

using test::noise;
using test::VoxelFn;

Frames make_frames(int w, int h, int n, int channels, const VoxelFn& f) {
  Frames v{{w, h, channels}, {}};
  for (int t = 0; t < n; ++t) {
    std::vector<std::uint8_t> frame(v.layout.bytes());
    std::size_t k = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < channels; ++c) frame[k++] = f(x, y, t, c);
    v.frames.push_back(std::move(frame));
  }
  return v;
}

// Smooth structure (soft balls of different brightness and colour, a moving
// bar) over faint noise: surfaces for iso, gradients for composite.
std::uint8_t blobs(int x, int y, int t, int c) {
  struct Ball {
    double x, y, t, r, level;
  };
  static constexpr Ball kBalls[] = {{30, 20, 14, 11, 230}, {62, 38, 26, 13, 170}, {20, 48, 30, 8, 120}};
  double value = noise(x, y, t, c) % 24;
  for (const Ball& b : kBalls) {
    const double r = std::hypot(x - b.x, y - b.y, t - b.t);
    value = std::max(value, b.level * std::clamp(1.5 - r / b.r, 0.0, 1.0) + 20 * c * (b.level > 150 ? 1 : -1));
  }
  if (x >= 40 + t / 2 && x < 48 + t / 2 && y >= 4 && y < 12) value = 200 - 40 * c;
  return static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
}

// 48 frames of car-detection.mp4 at a quarter size (4x4 box filter): 192x108x48 RGB.
const Frames& footage() {
  static const Frames frames = [] {
    Frames out;
    auto reader = open_reader(test::source_path("tests/data/media/car-detection.mp4"), {});
    EXPECT_TRUE(reader) << (reader ? "" : reader.error().message);
    if (!reader) return out;
    MemoryBudget budget(std::uint64_t{1} << 32);
    auto clip = load_clip(**reader, "car-detection.mp4", FrameRange{100, 148}, budget);
    EXPECT_TRUE(clip) << (clip ? "" : clip.error().message);
    if (!clip) return out;
    const Volume& full = clip->components[0];
    EXPECT_EQ(full.layout().channels, 3);
    const std::size_t row = full.layout().row_bytes();
    return make_frames(full.layout().width / 4, full.layout().height / 4, 48, 3, [&](int x, int y, int t, int c) {
      int sum = 0;
      for (int dy = 0; dy < 4; ++dy)
        for (int dx = 0; dx < 4; ++dx)
          sum += full.frame_at(
              static_cast<std::size_t>(t))[row * (4 * y + dy) + static_cast<std::size_t>(3 * (4 * x + dx) + c)];
      return static_cast<std::uint8_t>((sum + 8) / 16);
    });
  }();
  return frames;
}

double psnr(const Image& a, const Image& b) {
  EXPECT_EQ(a.pixels.size(), b.pixels.size());
  if (a.pixels.size() != b.pixels.size() || a.pixels.empty()) return 0;
  double sum = 0;
  for (std::size_t k = 0; k < a.pixels.size(); ++k) {
    const double d = static_cast<double>(a.pixels[k]) - static_cast<double>(b.pixels[k]);
    sum += d * d;
  }
  const double mse = sum / static_cast<double>(a.pixels.size());
  return mse == 0 ? std::numeric_limits<double>::infinity() : 10 * std::log10(255.0 * 255.0 / mse);
}

std::uint8_t px(const Image& image, int x, int y, int c) {
  return image.row(y)[3 * x + c];
}

std::string describe(const ViewSettings& s) {
  char text[256];
  std::snprintf(text, sizeof text, "%s az %.0f el %.0f zoom %.2f%s%s step %.2f %dx%d min %g max %g range %g",
                to_string(s.mode), s.camera.azimuth, s.camera.elevation, s.camera.zoom,
                s.camera.perspective ? " perspective" : "", s.color ? " color" : "", s.step, s.width, s.height,
                s.threshold_min, s.threshold_max, s.threshold_range);
  return text;
}

class GlesViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto gles = open_gles_renderer();
    if (!gles) GTEST_SKIP() << "no GLES renderer here: " << gles.error().message;
    gpu_ = std::move(gles.value());
    cpu_ = make_software_renderer();
  }

  // Both renderers hold `frames` (the last `capacity` of them, 0: all).
  void load(const Frames& frames, int capacity = 0) {
    const int n = capacity > 0 ? capacity : static_cast<int>(frames.frames.size());
    for (Renderer* r : {cpu_.get(), gpu_.get()}) {
      auto allocated = r->allocate(frames.layout, n);
      ASSERT_TRUE(allocated) << r->name() << ": " << allocated.error().message;
      for (const auto& frame : frames.frames) {
        auto pushed = r->push(frame.data());
        ASSERT_TRUE(pushed) << r->name() << ": " << pushed.error().message;
      }
    }
    ASSERT_EQ(cpu_->depth(), gpu_->depth());
  }

  static Image render(Renderer& r, const ViewSettings& s) {
    Image out;
    auto done = r.render_view(s, out);
    EXPECT_TRUE(done) << r.name() << ": " << done.error().message;
    return out;
  }

  // gles vs software on one view; returns the PSNR.
  double expect_close(const ViewSettings& s, double min_psnr = kMinPsnr) {
    const Image want = render(*cpu_, s);
    const Image got = render(*gpu_, s);
    EXPECT_EQ(got.layout, want.layout) << describe(s);
    const double db = psnr(want, got);
    EXPECT_GE(db, min_psnr) << describe(s);
    int max_diff = 0;
    std::size_t differing = 0;
    for (std::size_t k = 0; k < want.pixels.size() && k < got.pixels.size(); ++k) {
      const int d = std::abs(int{want.pixels[k]} - int{got.pixels[k]});
      max_diff = std::max(max_diff, d);
      differing += d != 0 ? 1 : 0;
    }
    worst_ = std::min(worst_, db);
    std::printf("[ measure  ] %-90s %6.1f dB, %zu of %zu values differ, max %d\n", describe(s).c_str(), db, differing,
                want.pixels.size(), max_diff);
    return db;
  }

  // The cameras and modes every volume is checked with.
  void expect_all_close(int width, int height, bool rgb) {
    const Camera cameras[] = {Camera{}, Camera{30, 20, 1, false}, Camera{30, 20, 1, true}, Camera{-65, 35, 1.4, true},
                              Camera{120, -15, 0.8, false}};
    for (const Camera& camera : cameras) {
      for (ViewMode mode : {ViewMode::Composite, ViewMode::Mip, ViewMode::MinIp, ViewMode::Iso}) {
        for (bool color : {false, true}) {
          if (color && !rgb) continue;
          ViewSettings s;
          s.mode = mode;
          s.camera = camera;
          s.color = color;
          s.width = width;
          s.height = height;
          s.iso = 110;
          s.transfer.opacity_max = 0.15;
          expect_close(s);
        }
      }
    }
  }

  // Thresholds, transfer function, step, size, background, overlays.
  void expect_variants_close(int width, int height) {
    ViewSettings base;
    base.camera = {30, 20, 1, false};
    base.width = width;
    base.height = height;
    for (ViewMode mode : {ViewMode::Composite, ViewMode::Mip, ViewMode::MinIp, ViewMode::Iso}) {
      ViewSettings s = base;
      s.mode = mode;
      s.iso = 90;
      s.threshold_min = 60;
      expect_close(s);
      s.threshold_min = ViewSettings::kUnset;
      s.threshold_max = 180;
      expect_close(s);
      s.threshold_max = ViewSettings::kUnset;
      s.threshold_range = 120;
      s.iso = 100;
      expect_close(s);
    }
    ViewSettings tf = base;
    tf.transfer = {40, 180, 0.3, {255, 0, 40}, {0, 80, 255}};
    tf.background = {10, 20, 30};
    expect_close(tf);
    tf.step = 0.5;
    expect_close(tf);
    tf.step = 2.5;
    tf.camera.perspective = true;
    expect_close(tf);
    ViewSettings big = base;
    big.mode = ViewMode::Mip;
    big.width = width * 3 / 2;
    big.height = height;
    big.camera.zoom = 2.2;
    big.outline = true;
    big.planes = {plane_from_axes({-0.5, -0.5, 20}, {1, 0, 0.1}, {0, 1, 0})};
    expect_close(big);
  }

  std::unique_ptr<Renderer> cpu_;
  std::unique_ptr<Renderer> gpu_;
  double worst_ = std::numeric_limits<double>::infinity();
};

TEST_F(GlesViewTest, MatchesSoftwareOnFootage) {
  const Frames& frames = footage();
  ASSERT_FALSE(frames.frames.empty());
  load(frames);
  expect_all_close(frames.layout.width, frames.layout.height, true);
  expect_variants_close(frames.layout.width, frames.layout.height);
  std::printf("[ measure  ] footage: worst PSNR %.1f dB\n", worst_);
}

TEST_F(GlesViewTest, MatchesSoftwareOnSyntheticVolumes) {
  for (int channels : {1, 3, 4}) {
    SCOPED_TRACE(std::to_string(channels) + " channels");
    load(make_frames(96, 64, 40, channels, blobs));
    if (channels == 4) {  // RGBA: the first three channels, as RGB
      ViewSettings s;
      s.camera = {30, 20, 1, true};
      s.color = true;
      for (ViewMode mode : {ViewMode::Composite, ViewMode::Mip, ViewMode::Iso}) {
        s.mode = mode;
        expect_close(s);
      }
      continue;
    }
    expect_all_close(96, 64, channels >= 3);
    expect_variants_close(96, 64);
  }
  std::printf("[ measure  ] synthetic: worst PSNR %.1f dB\n", worst_);
}

// Grey + alpha: channel 0 is the value (view.h), so the view is that of the
// grey volume of channel 0, to the bit (the same shader reads both).
TEST_F(GlesViewTest, GreyAlphaViewsChannelZero) {
  const auto grey_alpha = [](int x, int y, int t, int c) { return c == 0 ? blobs(x, y, t, 0) : noise(x, y, t, 7); };
  const Frames two = make_frames(64, 48, 30, 2, grey_alpha);
  const Frames one = make_frames(64, 48, 30, 1, grey_alpha);
  std::vector<ViewSettings> cases;
  for (ViewMode mode : {ViewMode::Composite, ViewMode::Mip, ViewMode::MinIp, ViewMode::Iso}) {
    ViewSettings s;
    s.mode = mode;
    s.camera = {30, 20, 1, true};
    s.color = true;  // no colour in a grey volume
    s.iso = 110;
    cases.push_back(s);
  }
  std::vector<Image> want;
  load(one);
  for (const ViewSettings& s : cases) want.push_back(render(*gpu_, s));
  load(two);
  for (std::size_t k = 0; k < cases.size(); ++k) {
    EXPECT_EQ(render(*gpu_, cases[k]).pixels, want[k].pixels) << describe(cases[k]);
  }
}

// The oracle: the column (x, y, *) reduced, per channel or by luminance.
void expect_column_extremum(const Frames& v, const Image& image, bool per_channel, bool is_max) {
  const PlaneLayout& l = v.layout;
  ASSERT_EQ(image.layout.width, l.width);
  ASSERT_EQ(image.layout.height, l.height);
  for (int y = 0; y < l.height; ++y) {
    for (int x = 0; x < l.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        float best = is_max ? -1.0f : 256.0f;
        for (const auto& frame : v.frames) {
          const std::uint8_t* voxel = frame.data() + l.row_bytes() * y + static_cast<std::size_t>(x) * l.channels;
          const float value = per_channel ? static_cast<float>(voxel[c]) : voxel_luminance(voxel, l.channels);
          best = is_max ? std::max(best, value) : std::min(best, value);
        }
        ASSERT_EQ(px(image, x, y, c), static_cast<std::uint8_t>(std::lround(best))) << x << "," << y << " c" << c;
      }
    }
  }
}

TEST_F(GlesViewTest, DefaultMipIsExactlyThePerPixelMaximum) {
  for (int channels : {1, 3}) {
    SCOPED_TRACE(std::to_string(channels) + " channels");
    const Frames v = make_frames(53, 37, 29, channels, noise);
    load(v);
    ViewSettings s;
    s.mode = ViewMode::Mip;
    expect_column_extremum(v, render(*gpu_, s), false, true);
    s.mode = ViewMode::MinIp;
    expect_column_extremum(v, render(*gpu_, s), false, false);
    if (channels == 3) {
      s.color = true;
      expect_column_extremum(v, render(*gpu_, s), true, false);
      s.mode = ViewMode::Mip;
      expect_column_extremum(v, render(*gpu_, s), true, true);
    }
  }
  // The real clip too: its luminance is the CPU's to the bit.
  const Frames& frames = footage();
  ASSERT_FALSE(frames.frames.empty());
  load(frames);
  ViewSettings s;
  s.mode = ViewMode::Mip;
  expect_column_extremum(frames, render(*gpu_, s), false, true);
}

// Bright (200..255) balls in noise that is "bright" too (60..99): with
// threshold-min 100 no voxel of the noise may show, whatever the camera.
std::uint8_t ball_in_noise(int x, int y, int t, bool with_noise) {
  const double r = std::min(std::hypot(x - 20.0, y - 14.0, t - 12.0), std::hypot(x - 34.0, y - 20.0, t - 6.0));
  if (r < 8) return static_cast<std::uint8_t>(200 + noise(x, y, t, 0) % 56);
  return with_noise ? static_cast<std::uint8_t>(60 + noise(x, y, t, 1) % 40) : std::uint8_t{0};
}

TEST_F(GlesViewTest, ThresholdMinIgnoresEveryVoxelBelowIt) {
  const Frames noisy =
      make_frames(44, 30, 24, 1, [](int x, int y, int t, int) { return ball_in_noise(x, y, t, true); });
  const Frames clean =
      make_frames(44, 30, 24, 1, [](int x, int y, int t, int) { return ball_in_noise(x, y, t, false); });
  load(clean);
  std::vector<Image> clean_images;
  std::vector<ViewSettings> cases;
  for (ViewMode mode : {ViewMode::Mip, ViewMode::MinIp, ViewMode::Composite}) {
    ViewSettings s;
    s.mode = mode;
    s.threshold_min = 100;
    s.transfer.opacity_low = 0;  // the noise would be visible without the threshold
    s.transfer.opacity_max = 0.2;
    s.background = {0, 0, 0};
    cases.push_back(s);
    clean_images.push_back(render(*gpu_, s));
  }
  load(noisy);
  // Default camera: samples at voxel centres, so the noisy view is the clean one.
  for (std::size_t k = 0; k < cases.size(); ++k) {
    SCOPED_TRACE(to_string(cases[k].mode));
    EXPECT_EQ(render(*gpu_, cases[k]).pixels, clean_images[k].pixels);
    ViewSettings unthresholded = cases[k];
    unthresholded.threshold_min = ViewSettings::kUnset;
    EXPECT_NE(render(*gpu_, unthresholded).pixels, clean_images[k].pixels);
  }
  // Any camera: a MIP / MinIP pixel is the background or a luminance >= 100.
  for (const Camera& camera : {Camera{30, 20, 1, false}, Camera{-50, 30, 1.3, true}, Camera{90, 0, 1, false}}) {
    for (ViewMode mode : {ViewMode::Mip, ViewMode::MinIp}) {
      ViewSettings s;
      s.mode = mode;
      s.camera = camera;
      s.threshold_min = 100;
      s.background = {0, 0, 0};
      const Image image = render(*gpu_, s);
      int shown = 0;
      for (std::uint8_t value : image.pixels) {
        ASSERT_TRUE(value == 0 || value >= 100) << describe(s) << ": " << int{value};
        shown += value != 0 ? 1 : 0;
      }
      EXPECT_GT(shown, 100) << describe(s);
      s.threshold_min = ViewSettings::kUnset;
      const Image all = render(*gpu_, s);
      EXPECT_TRUE(std::any_of(all.pixels.begin(), all.pixels.end(), [](std::uint8_t v) { return v > 0 && v < 100; }))
          << describe(s) << ": the noise shows without the threshold";
    }
  }
}

// After more pushes than capacity the ring holds the newest frames: the view
// is the software one given the same pushes, and the GPU's own view of a
// fresh ring holding only those frames.
TEST_F(GlesViewTest, WrappedRingIsViewedInTimeOrder) {
  // Frame t is a thin bright bar at x = 2 t (the time order shows in x-t views).
  const Frames all = make_frames(80, 24, 37, 3, [](int x, int y, int t, int c) {
    if (x >= 2 * t && x < 2 * t + 3 && y >= 6 && y < 18) return static_cast<std::uint8_t>(255 - 60 * c);
    return static_cast<std::uint8_t>(noise(x, y, t, c) % 40);
  });
  for (int pushes : {20, 23, 37}) {
    SCOPED_TRACE(std::to_string(pushes) + " pushes");
    Frames pushed{all.layout, {all.frames.begin(), all.frames.begin() + pushes}};
    load(pushed, 16);
    ASSERT_EQ(gpu_->depth(), 16);
    const Frames held{all.layout, {pushed.frames.end() - 16, pushed.frames.end()}};
    std::vector<ViewSettings> cases;
    for (ViewMode mode : {ViewMode::Mip, ViewMode::Composite, ViewMode::Iso}) {
      for (const Camera& camera : {Camera{}, Camera{90, 0, 1, false}, Camera{30, 20, 1, true}}) {
        ViewSettings s;
        s.mode = mode;
        s.camera = camera;
        s.color = true;
        s.width = 80;
        s.height = 40;
        s.iso = 150;
        s.transfer.opacity_max = 0.3;
        cases.push_back(s);
      }
    }
    std::vector<Image> wrapped;
    for (const ViewSettings& s : cases) {
      expect_close(s);
      wrapped.push_back(render(*gpu_, s));
    }
    load(held);  // a fresh ring of exactly the frames held, in time order
    for (std::size_t k = 0; k < cases.size(); ++k) {
      EXPECT_EQ(render(*gpu_, cases[k]).pixels, wrapped[k].pixels) << describe(cases[k]);
    }
    ViewSettings mip;
    mip.mode = ViewMode::Mip;
    mip.color = true;
    load(pushed, 16);
    expect_column_extremum(held, render(*gpu_, mip), true, true);
  }
}

TEST_F(GlesViewTest, RefusesWithOneLineReasons) {
  Image out;
  ViewSettings s;
  auto empty = gpu_->render_view(s, out);
  ASSERT_FALSE(empty);
  load(make_frames(16, 12, 4, 3, noise));
  s.step = 0;
  auto bad = gpu_->render_view(s, out);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("step"), std::string::npos) << bad.error().message;
  s = {};
  s.width = 32768;
  s.height = 2;
  auto huge = gpu_->render_view(s, out);
  if (huge) GTEST_SKIP() << "this GL takes 32768-pixel views";
  EXPECT_NE(huge.error().message.find("GL_MAX_VIEWPORT_DIMS"), std::string::npos) << huge.error().message;
  EXPECT_EQ(huge.error().message.find('\n'), std::string::npos);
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

// Reports the time of a 512x512 composite and MIP view of a 128^3 volume on
// each backend (llvmpipe is expected to be slow; a real GPU is not).
TEST_F(GlesViewTest, TimedOn128Cubed) {
  load(make_frames(128, 128, 128, 1, [](int x, int y, int t, int c) { return blobs(x * 3 / 4, y / 2, t / 3, c); }));
  for (ViewMode mode : {ViewMode::Composite, ViewMode::Mip}) {
    ViewSettings s;
    s.mode = mode;
    s.camera = {30, 20, 1, false};
    s.width = s.height = 512;
    s.transfer.opacity_max = 0.05;
    expect_close(s);
    Image out;
    const double gles_ms = median_ms([&] { EXPECT_TRUE(gpu_->render_view(s, out)); }, 3);
    const double cpu_ms = median_ms([&] { EXPECT_TRUE(cpu_->render_view(s, out)); }, 3);
    std::printf("[ measure  ] 512x512 %s view of 128^3 grey (az 30, el 20): gles %.1f ms, software %.1f ms\n",
                to_string(mode), gles_ms, cpu_ms);
  }
}

}  // namespace
}  // namespace stfx
