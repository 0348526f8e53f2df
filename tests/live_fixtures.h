// Shared scenes and helpers of the live-effect tests (live_*_test.cpp):
// coded frames whose pixels say which push they came from, moving squares,
// rolling buffers, and one-call renders. Included by each of those test
// binaries (one translation unit each, so plain definitions are fine).
#pragma once
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <vector>
#include "control/config.h"
#include "io/map_image.h"
#include "live/easing.h"
#include "live/effect.h"
#include "live/frame_intake.h"
#include "live/liquid_time.h"
#include "live/live_volume.h"
#include "live/plane_effect.h"
#include "live/time_map.h"
#include "software/software_renderer.h"
#include "synthetic.h"
#include "test_support.h"

namespace stfx::live_test {

constexpr int kW = 64;

constexpr int kH = 48;

FrameFormat rgb(int w, int h) {
  return {w, h, ColourModel::Rgb};
}

// Frame of push index k: channel 0 = step * k (mod 256), channel 1 = 4x, channel 2 = 5y.
Frame coded_frame(int k, int w = kW, int h = kH, int step = 8) {
  Frame f;
  f.allocate(rgb(w, h));
  std::uint8_t* p = f.planes[0].pixels.data();
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x, p += 3) {
      p[0] = static_cast<std::uint8_t>((step * k) & 255);
      p[1] = static_cast<std::uint8_t>((4 * x) & 255);
      p[2] = static_cast<std::uint8_t>((5 * y) & 255);
    }
  }
  return f;
}

// A bright square (255 in every channel) on black moving along x, its left
// edge at x0 + speed * k, exact area coverage at its vertical edges.
Frame square_frame(int k, double x0, double speed, int side = 8, int y0 = 20, int w = kW, int h = kH) {
  Frame f;
  f.allocate(rgb(w, h));
  std::fill(f.planes[0].pixels.begin(), f.planes[0].pixels.end(), std::uint8_t{0});
  const double left = x0 + speed * k;
  const double right = left + side;
  for (int x = 0; x < w; ++x) {
    const double coverage = std::max(0.0, std::min<double>(x + 1, right) - std::max<double>(x, left));
    const auto value = static_cast<std::uint8_t>(std::lround(255.0 * std::min(1.0, coverage)));
    for (int y = y0; y < y0 + side && y < h; ++y) {
      std::uint8_t* p = f.planes[0].pixels.data() + (static_cast<std::size_t>(y) * w + x) * 3;
      p[0] = p[1] = p[2] = value;
    }
  }
  return f;
}

// Intensity-weighted centroid along x of channel 0 of an RGB frame.
double centroid_x(const Frame& f) {
  const int w = f.format.width;
  const int h = f.format.height;
  double sum = 0;
  double weighted = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double v = f.planes[0].pixels[(static_cast<std::size_t>(y) * w + x) * 3];
      sum += v;
      weighted += v * (x + 0.5);
    }
  }
  return sum > 0 ? weighted / sum : std::nan("");
}

// The rolling buffer of the live tests as the pieces have it: the software
// renderer holds it (live/live_volume.h) and the piece's intake decides what
// goes in (step, prefill). Effects sample it through renderer().
class LiveRig {
 public:
  LiveRig(int capacity, int step, bool prefill, int w, int h) : intake_({capacity, step, prefill}), format_(rgb(w, h)) {
    EXPECT_TRUE(renderer_.allocate(format_.plane(0), capacity));
  }
  // Offers one input frame; returns whether it was kept.
  bool offer(const Frame& frame) {
    const int copies = intake_.copies_of_next(renderer_.depth());
    for (int k = 0; k < copies; ++k) EXPECT_TRUE(renderer_.push(frame.planes[0].pixels.data()));
    return copies > 0;
  }
  [[nodiscard]] const FrameFormat& format() const { return format_; }
  [[nodiscard]] const LiveVolume& ring() const { return renderer_.frames(); }
  [[nodiscard]] int capacity() const { return ring().capacity(); }
  [[nodiscard]] int size() const { return ring().size(); }
  [[nodiscard]] bool empty() const { return ring().empty(); }
  [[nodiscard]] int step() const { return intake_.options().step; }
  [[nodiscard]] std::uint64_t offered() const { return intake_.offered(); }
  [[nodiscard]] const std::uint8_t* frame_by_age(int age) const { return ring().frame_by_age(age); }
  [[nodiscard]] const std::uint8_t* const* ages() const { return ring().ages(); }
  [[nodiscard]] VolumeView view() const { return ring().view(); }
  // Effects render through it (sampling changes nothing the tests read).
  [[nodiscard]] Renderer& renderer() const { return renderer_; }

 private:
  FrameIntake intake_;
  FrameFormat format_;
  mutable SoftwareRenderer renderer_;
};

LiveRig make_live(int capacity, int step = 1, bool prefill = false, int w = kW, int h = kH) {
  return LiveRig(capacity, step, prefill, w, h);
}

// A buffer of `capacity` coded frames 0 .. capacity - 1 (the newest is capacity - 1).
LiveRig coded_live(int capacity, int w = kW, int h = kH, int code_step = 8) {
  LiveRig live = make_live(capacity, 1, false, w, h);
  for (int k = 0; k < capacity; ++k) live.offer(coded_frame(k, w, h, code_step));
  return live;
}

Frame render(Effect& effect, const LiveRig& live, int threads = 1, double scene_time = 0.0, double dt = 0.0,
             const PresenceSnapshot& presence = PresenceSnapshot{}) {
  Frame out;
  out.allocate(live.format());
  const RenderContext ctx{live.renderer(), scene_time, dt, presence, threads};
  EXPECT_TRUE(effect.render(ctx, out));
  return out;
}

bool same_as_age(const Frame& out, const LiveRig& live, int age) {
  return std::memcmp(out.planes[0].pixels.data(), live.frame_by_age(age), out.planes[0].pixels.size()) == 0;
}

std::uint8_t at(const Frame& f, int x, int y, int c) {
  return f.planes[0].pixels[(static_cast<std::size_t>(y) * f.format.width + x) * 3 + c];
}

// Channels 1 and 2 of a coded scene are the same in every frame: any delay keeps them.
void expect_space_codes(const Frame& out) {
  for (int y = 0; y < out.format.height; ++y) {
    for (int x = 0; x < out.format.width; ++x) {
      ASSERT_EQ(at(out, x, y, 1), (4 * x) & 255) << "x " << x << " y " << y;
      ASSERT_EQ(at(out, x, y, 2), (5 * y) & 255) << "x " << x << " y " << y;
    }
  }
}

// The short form as the config parser stores it (origin, u, v filled in).
PlaneConfig short_plane(double age, double tilt_x = 0.0, double tilt_y = 0.0) {
  PlaneConfig p;
  p.short_form = true;
  p.age = age;
  p.tilt_x = tilt_x;
  p.tilt_y = tilt_y;
  p.origin = {0.0, 0.0, age - tilt_x / 2.0 - tilt_y / 2.0};
  p.u = {1.0, 0.0, tilt_x};
  p.v = {0.0, 1.0, tilt_y};
  return p;
}

std::unique_ptr<TimeMapEffect> time_map(const TimeMapConfig& config, int capacity, const GreyMap* image = nullptr,
                                        int w = kW, int h = kH) {
  auto effect = TimeMapEffect::create(config, image, w, h, capacity);
  EXPECT_TRUE(effect) << effect.error().message;
  return effect ? std::move(effect.value()) : nullptr;
}

std::unique_ptr<PlaneEffect> planes(const PlanesConfig& config, int capacity, int w = kW, int h = kH) {
  auto effect = PlaneEffect::create(config, Interpolation::Linear, w, h, capacity);
  EXPECT_TRUE(effect) << effect.error().message;
  return effect ? std::move(effect.value()) : nullptr;
}

constexpr int kCap = 32;  // coded buffer: frames 0..31, newest code 248, 8 codes per frame

// The time code a delay of d frames must show in the 32-frame coded buffer
// (clamped to the buffer, linear between frames).
double code_at_delay(double d) {
  return 8.0 * (kCap - 1 - std::clamp(d, 0.0, kCap - 1.0));
}

void expect_delays(const Frame& out, const std::vector<double>& delay, double tolerance = 0.6) {
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const double d = delay[static_cast<std::size_t>(y) * kW + x];
      ASSERT_NEAR(at(out, x, y, 0), code_at_delay(d), tolerance) << "x " << x << " y " << y << " delay " << d;
    }
  }
  expect_space_codes(out);
}

std::vector<double> delays(double (*fn)(int, int, void*), void* arg = nullptr) {
  std::vector<double> d(static_cast<std::size_t>(kW) * kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) d[static_cast<std::size_t>(y) * kW + x] = fn(x, y, arg);
  }
  return d;
}

// Writes a one-channel map through OpenImageIO (values in [0, 1]).
void write_map(const std::string& path, int w, int h, OIIO::TypeDesc type, const std::vector<float>& values) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << path << ": " << OIIO::geterror();
  OIIO::ImageSpec spec(w, h, 1, type);
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, values.data())) << out->geterror();
  ASSERT_TRUE(out->close());
}

GreyMap load_map(const std::string& path) {
  MemoryBudget budget = MemoryBudget::from_physical_ram();
  auto map = load_map_image(path, budget);
  EXPECT_TRUE(map) << map.error().message;
  EXPECT_EQ(budget.used(), 0u);
  return map ? std::move(map.value()) : GreyMap{};
}

GreyMap uniform_map(int w, int h, float value) {
  return GreyMap{w, h, std::vector<float>(static_cast<std::size_t>(w) * h, value)};
}

constexpr double kSquareX0 = 4.0;

constexpr double kSpeed = 1.0;  // pixels per pushed frame

// Renders `slices` outputs of an interpolate sweep, pushing one new frame of
// the moving square before each; returns the centroids.
std::vector<double> sweep_centroids(double back_age, int slices, int capacity = 32) {
  LiveRig live = make_live(capacity, 1, false);
  for (int k = 0; k < capacity - 1; ++k) live.offer(square_frame(k, kSquareX0, kSpeed));
  PlanesConfig config;
  config.mode = PlaneMode::Interpolate;
  config.front = short_plane(0.0);
  config.back = short_plane(back_age);
  config.slices = slices;
  auto effect = planes(config, capacity);
  std::vector<double> xs;
  for (int n = 0; n < slices; ++n) {
    live.offer(square_frame(capacity - 1 + n, kSquareX0, kSpeed));
    xs.push_back(centroid_x(render(*effect, live)));
  }
  return xs;
}

std::vector<int> plane_ages_over(PlaneEffect& effect, const LiveRig& live, int outputs) {
  std::vector<int> ages;
  for (int n = 0; n < outputs; ++n) {
    const Frame out = render(effect, live);
    int found = -1;
    for (int a = 0; a < live.capacity(); ++a) {
      if (same_as_age(out, live, a)) {
        found = a;
        break;
      }
    }
    ages.push_back(found);
  }
  return ages;
}

Track track(std::vector<std::array<double, 2>> keys, const std::string& ease, const std::string& repeat = "hold") {
  EaseTrack config;
  config.param = "front.age";
  config.keys = std::move(keys);
  // By the names a config spells them (the tests read better so).
  config.ease = enum_from<Ease>(kEases, ease).value();
  config.repeat = enum_from<Repeat>(kRepeats, repeat).value();
  auto t = Track::create(config);
  EXPECT_TRUE(t) << t.error().message;
  return std::move(t.value());
}

// 40 x 40 with a field divisor of 8: a 5 x 5 field whose cell (1, 2) is
// centred on (0.3, 0.5), so a visitor there is at full presence on a cell.
constexpr int kLW = 40;

constexpr int kLH = 40;

constexpr int kLCap = 64;

constexpr double kDt = 1.0 / 50.0;

LiquidConfig liquid_config() {
  LiquidConfig config;
  config.depth = 30.0;
  config.radius = 0.15;
  config.attack = 0.2;
  config.relax = 0.5;
  config.field_divisor = 8;
  return config;
}

std::unique_ptr<LiquidTimeEffect> liquid(const LiquidConfig& config) {
  auto effect = LiquidTimeEffect::create(config, kLW, kLH, kLCap);
  EXPECT_TRUE(effect) << effect.error().message;
  return effect ? std::move(effect.value()) : nullptr;
}

PresenceSnapshot visitor_at(float x, float y, float weight = 1.0f) {
  PresenceSnapshot p;
  p.add({x, y, weight, 1});
  return p;
}

// The field after `seconds` of a visitor standing at (0.3, 0.5), stepped at dt.
double delay_after(const LiquidConfig& config, double seconds, double dt) {
  auto effect = liquid(config);
  const PresenceSnapshot here = visitor_at(0.3f, 0.5f);
  const int steps = static_cast<int>(std::lround(seconds / dt));
  for (int s = 0; s < steps; ++s) effect->step(here, dt);
  return effect->delay_at(0.3, 0.5);
}

}  // namespace stfx::live_test
