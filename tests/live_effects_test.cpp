// The live effects by their physics, on small synthetic scenes pushed frame by
// frame into the rolling buffer: the buffer's ages, the time map's polarity,
// generators and interpolation, the planes effect's motion (standstill,
// reversal, slow motion), Liquid Time's field dynamics, keyframe tracks,
// crossfades and thread-count determinism.
//
// Most scenes use "coded" frames whose pixels name their own coordinates:
// channel 0 = the time code (a fixed step per push index), channel 1 = 4 x,
// channel 2 = 5 y. A delay of d frames must then show channel 0 = the code of
// (newest index - d), interpolated linearly, and channels 1 and 2 unchanged.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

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
#include "live/liquid_time.h"
#include "live/live_volume.h"
#include "live/plane_effect.h"
#include "live/time_map.h"
#include "synthetic.h"
#include "test_support.h"

namespace stfx {
namespace {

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

LiveVolume make_live(int capacity, int step = 1, bool prefill = false, int w = kW, int h = kH) {
  MemoryBudget budget = MemoryBudget::from_physical_ram();
  auto live = LiveVolume::create(rgb(w, h), {capacity, step, prefill}, budget);
  EXPECT_TRUE(live) << live.error().message;
  return std::move(live.value());
}

// A buffer of `capacity` coded frames 0 .. capacity - 1 (the newest is capacity - 1).
LiveVolume coded_live(int capacity, int w = kW, int h = kH, int code_step = 8) {
  LiveVolume live = make_live(capacity, 1, false, w, h);
  for (int k = 0; k < capacity; ++k) live.offer(coded_frame(k, w, h, code_step));
  return live;
}

Frame render(Effect& effect, const LiveVolume& live, int threads = 1, double scene_time = 0.0, double dt = 0.0,
             const PresenceSnapshot& presence = PresenceSnapshot{}) {
  Frame out;
  out.allocate(live.format());
  const RenderContext ctx{live, scene_time, dt, presence, threads};
  EXPECT_TRUE(effect.render(ctx, out));
  return out;
}

bool same_as_age(const Frame& out, const LiveVolume& live, int age) {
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

// ---- LiveVolume --------------------------------------------------------------

TEST(LiveVolume, AgesCountFromTheNewestAndClampToTheOldestWhileFilling) {
  LiveVolume live = make_live(8);
  EXPECT_TRUE(live.empty());
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(live.offer(coded_frame(k)));
  EXPECT_EQ(live.size(), 5);
  EXPECT_EQ(live.capacity(), 8);
  for (int age = 0; age < 5; ++age) EXPECT_EQ(live.frame_by_age(age)[0], 8 * (4 - age)) << "age " << age;
  // Beyond the frames held: the oldest held (frame 0), never garbage; below 0: the newest.
  for (int age = 5; age < 12; ++age) EXPECT_EQ(live.frame_by_age(age), live.frame_by_age(4)) << "age " << age;
  EXPECT_EQ(live.frame_by_age(-3), live.frame_by_age(0));
  for (int age = 0; age < 8; ++age) EXPECT_EQ(live.ages()[age], live.frame_by_age(age)) << "age " << age;
  // The frames are copies: the whole frame round-trips.
  const Frame f3 = coded_frame(3);
  EXPECT_EQ(std::memcmp(live.frame_by_age(1), f3.planes[0].pixels.data(), f3.planes[0].pixels.size()), 0);
  // Past capacity the oldest is dropped: ages 0..7 are frames 11..4.
  for (int k = 5; k < 12; ++k) live.offer(coded_frame(k));
  EXPECT_EQ(live.size(), 8);
  for (int age = 0; age < 8; ++age) EXPECT_EQ(live.frame_by_age(age)[0], 8 * (11 - age)) << "age " << age;
  EXPECT_EQ(live.frame_by_age(100)[0], 8 * 4);
}

TEST(LiveVolume, PrefillFillsEveryAgeWithTheFirstFrame) {
  LiveVolume live = make_live(8, 1, true);
  live.offer(coded_frame(7));
  EXPECT_EQ(live.size(), 8);
  for (int age = 0; age < 8; ++age) EXPECT_EQ(live.frame_by_age(age)[0], 56) << "age " << age;
  live.offer(coded_frame(9));
  EXPECT_EQ(live.frame_by_age(0)[0], 72);
  for (int age = 1; age < 8; ++age) EXPECT_EQ(live.frame_by_age(age)[0], 56) << "age " << age;
}

TEST(LiveVolume, StepKeepsEveryKthFrameOnly) {
  LiveVolume live = make_live(8, 3, false);
  std::vector<int> kept;
  for (int k = 0; k < 10; ++k) {
    if (live.offer(coded_frame(k))) kept.push_back(k);
  }
  EXPECT_EQ(kept, (std::vector<int>{0, 3, 6, 9}));
  EXPECT_EQ(live.offered(), 10u);
  EXPECT_EQ(live.step(), 3);
  ASSERT_EQ(live.size(), 4);
  for (int age = 0; age < 4; ++age) EXPECT_EQ(live.frame_by_age(age)[0], 8 * (9 - 3 * age)) << "age " << age;
}

TEST(LiveVolume, ViewIsInTimeOrder) {
  LiveVolume live = make_live(6);
  for (int k = 0; k < 4; ++k) live.offer(coded_frame(k));
  const VolumeView view = live.view();
  EXPECT_EQ(view.width, kW);
  EXPECT_EQ(view.height, kH);
  EXPECT_EQ(view.channels, 3);
  EXPECT_EQ(view.row_bytes, static_cast<std::size_t>(kW) * 3);
  ASSERT_EQ(view.depth, 6);
  for (int t = 0; t < 6; ++t) EXPECT_EQ(view.frames[t], live.frame_by_age(6 - 1 - t)) << "t " << t;
  EXPECT_EQ(view.frames[5][0], 24);  // newest
  EXPECT_EQ(view.frames[0][0], 0);   // clamped to the oldest held
}

TEST(LiveVolume, RejectsBadOptions) {
  MemoryBudget budget = MemoryBudget::from_physical_ram();
  EXPECT_FALSE(LiveVolume::create({kW, kH, ColourModel::Grey}, {8, 1, true}, budget));
  EXPECT_FALSE(LiveVolume::create(rgb(kW, kH), {1, 1, true}, budget));
  EXPECT_FALSE(LiveVolume::create(rgb(kW, kH), {8, 0, true}, budget));
}

// ---- time map ----------------------------------------------------------------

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

TEST(TimeMap, HorizontalBlackOldestFollowsTheFormula) {
  const LiveVolume live = coded_live(kCap);
  TimeMapConfig config;  // horizontal, black-oldest, depth = capacity - 1
  auto effect = time_map(config, kCap);
  const Frame out = render(*effect, live);
  // a = 1 - v, v = (x + 0.5) / W, delay = gain * a * depth + offset.
  expect_delays(out, delays([](int x, int, void*) { return 31.0 * (1.0 - (x + 0.5) / kW); }));
  EXPECT_LE(at(out, 0, 0, 0), 2);         // leftmost column: the oldest (31 * 0.992 frames)
  EXPECT_GE(at(out, kW - 1, 0, 0), 246);  // rightmost: about now
  // No banding: the ramp of delays gives a ramp of many distinct values.
  std::set<int> distinct;
  for (int x = 0; x < kW; ++x) distinct.insert(at(out, x, 10, 0));
  EXPECT_GE(distinct.size(), 60u);
}

TEST(TimeMap, WhiteOldestIsTheReverseAndInvertSwapsPolarity) {
  const LiveVolume live = coded_live(kCap);
  TimeMapConfig white;
  white.polarity = "white-oldest";
  auto w = time_map(white, kCap);
  const Frame out = render(*w, live);
  expect_delays(out, delays([](int x, int, void*) { return 31.0 * (x + 0.5) / kW; }));
  EXPECT_GE(at(out, 0, 0, 0), 246);
  EXPECT_LE(at(out, kW - 1, 0, 0), 2);

  TimeMapConfig inverted;
  inverted.invert = true;  // black-oldest on 1 - v is white-oldest on v
  auto inv = time_map(inverted, kCap);
  EXPECT_EQ(render(*inv, live).planes[0].pixels, out.planes[0].pixels);
}

TEST(TimeMap, VerticalAndRadialGenerators) {
  const LiveVolume live = coded_live(kCap);
  TimeMapConfig vertical;
  vertical.generator = "vertical";
  auto v = time_map(vertical, kCap);
  expect_delays(render(*v, live), delays([](int, int y, void*) { return 31.0 * (1.0 - (y + 0.5) / kH); }));

  TimeMapConfig radial;
  radial.generator = "radial";  // v = 1 at the centre: now; 0 at the corners: the oldest
  auto r = time_map(radial, kCap);
  expect_delays(render(*r, live), delays([](int x, int y, void*) {
                  return 31.0 * std::hypot(x + 0.5 - kW / 2.0, y + 0.5 - kH / 2.0) / std::hypot(kW / 2.0, kH / 2.0);
                }));
}

TEST(TimeMap, GainAndOffset) {
  const LiveVolume live = coded_live(kCap);
  TimeMapConfig config;
  config.gain = 0.5;
  config.offset = 3.0;
  auto effect = time_map(config, kCap);
  expect_delays(render(*effect, live),
                delays([](int x, int, void*) { return 0.5 * (1.0 - (x + 0.5) / kW) * 31.0 + 3.0; }));
  // The animation hooks write the same parameters.
  ASSERT_NE(effect->param("gain"), nullptr);
  ASSERT_NE(effect->param("offset"), nullptr);
  ASSERT_NE(effect->param("depth"), nullptr);
  EXPECT_EQ(effect->param("tilt"), nullptr);
  *effect->param("gain") = 0.0;
  *effect->param("offset") = 7.0;
  expect_delays(render(*effect, live), delays([](int, int, void*) { return 7.0; }));
  *effect->param("gain") = 1.0;
  *effect->param("offset") = 0.0;
  *effect->param("depth") = 10.0;
  expect_delays(render(*effect, live), delays([](int x, int, void*) { return 10.0 * (1.0 - (x + 0.5) / kW); }));
  // A large offset clamps to the oldest frame, a negative one to now.
  *effect->param("offset") = 100.0;
  EXPECT_TRUE(same_as_age(render(*effect, live), live, kCap - 1));
  *effect->param("offset") = -100.0;
  EXPECT_TRUE(same_as_age(render(*effect, live), live, 0));
}

TEST(TimeMap, FractionalDelayIsTheExactMeanOfTheNeighbours) {
  // Frames with every byte different between neighbours, odd and even values.
  LiveVolume live = make_live(16);
  for (int k = 0; k < 16; ++k) {
    Frame f;
    f.allocate(rgb(kW, kH));
    for (std::size_t i = 0; i < f.planes[0].pixels.size(); ++i) {
      f.planes[0].pixels[i] = static_cast<std::uint8_t>((i * 37 + static_cast<std::size_t>(k) * 101 + i / 7) & 255);
    }
    live.offer(f);
  }
  TimeMapConfig config;
  config.gain = 0.0;
  config.offset = 2.5;
  auto effect = time_map(config, 16);
  const Frame out = render(*effect, live);
  const std::uint8_t* a = live.frame_by_age(2);
  const std::uint8_t* b = live.frame_by_age(3);
  for (std::size_t i = 0; i < out.planes[0].pixels.size(); ++i) {
    const int sum = a[i] + b[i];
    ASSERT_EQ(out.planes[0].pixels[i], (sum + 1) / 2) << "byte " << i << ": " << int{a[i]} << ", " << int{b[i]};
  }
  // A whole-frame delay is that frame exactly.
  *effect->param("offset") = 6.0;
  EXPECT_TRUE(same_as_age(render(*effect, live), live, 6));
}

TEST(TimeMap, ShutterAveragesConsecutiveFrames) {
  const LiveVolume live = coded_live(kCap);
  TimeMapConfig config;
  config.gain = 0.0;
  config.offset = 2.0;
  config.shutter = 3;
  auto effect = time_map(config, kCap);
  const Frame out = render(*effect, live);
  // Mean of ages 2, 3, 4: the code of age 3.
  expect_delays(out, delays([](int, int, void*) { return 3.0; }), 0.0);
  // With shutter 4 at delay 1: ages 1..4, mean code of age 2.5 exactly.
  config.shutter = 4;
  config.offset = 1.0;
  auto four = time_map(config, kCap);
  expect_delays(render(*four, live), delays([](int, int, void*) { return 2.5; }), 0.0);
  // At the end of the buffer the shutter clamps to the oldest frame.
  config.shutter = 3;
  config.offset = 30.0;  // ages 30, 31, 31
  auto end = time_map(config, kCap);
  const Frame tail = render(*end, live);
  EXPECT_EQ(at(tail, 5, 5, 0), std::lround((8 + 0 + 0) / 3.0));
}

TEST(TimeMap, SlitScanStepsOneFramePerSlit) {
  const LiveVolume live = coded_live(kCap);
  TimeMapConfig config;
  config.generator = "slit-scan";
  config.slit_width = 4;
  auto effect = time_map(config, kCap);
  const Frame out = render(*effect, live);
  // 16 slits; the rightmost is now, each slit to the left one frame older.
  expect_delays(out, delays([](int x, int, void*) { return 15.0 - x / 4; }), 0.0);
  for (int x = 4; x < kW; x += 4) EXPECT_EQ(at(out, x, 0, 0) - at(out, x - 1, 0, 0), 8) << "slit edge at " << x;
  for (int x = 1; x < kW; ++x) {
    if (x % 4 != 0) {
      EXPECT_EQ(at(out, x, 0, 0), at(out, x - 1, 0, 0)) << "inside a slit at " << x;
    }
  }
  // A slit width that does not divide the width: the partial slit at the right is now.
  config.slit_width = 5;  // 13 slits, the last of 4 pixels
  auto odd = time_map(config, kCap);
  expect_delays(render(*odd, live), delays([](int x, int, void*) { return 12.0 - x / 5; }), 0.0);
}

TEST(TimeMap, NoiseIsSeededAndSmooth) {
  TimeMapConfig config;
  config.generator = "noise";
  config.noise_scale = 0.25;
  const auto a = age_fractions(config, nullptr, kW, kH, kCap).value();
  const auto b = age_fractions(config, nullptr, kW, kH, kCap).value();
  EXPECT_EQ(a, b);
  config.seed = 2;
  const auto c = age_fractions(config, nullptr, kW, kH, kCap).value();
  EXPECT_NE(a, c);
  float lo = 1, hi = 0, jump = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const float v = a[static_cast<std::size_t>(y) * kW + x];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      if (x > 0) jump = std::max(jump, std::fabs(v - a[static_cast<std::size_t>(y) * kW + x - 1]));
    }
  }
  EXPECT_GE(lo, 0.0f);
  EXPECT_LE(hi, 1.0f);
  EXPECT_GT(hi - lo, 0.2f);  // it varies
  EXPECT_LT(jump, 0.2f);     // smoothly (16-pixel features)
}

TEST(TimeMap, RejectsUnknownNames) {
  TimeMapConfig config;
  config.generator = "spiral";
  EXPECT_FALSE(TimeMapEffect::create(config, nullptr, kW, kH, kCap));
  config = {};
  config.polarity = "sideways";
  EXPECT_FALSE(TimeMapEffect::create(config, nullptr, kW, kH, kCap));
  config = {};
  config.fit = "cover";
  EXPECT_FALSE(TimeMapEffect::create(config, nullptr, kW, kH, kCap));
  config = {};
  config.image = "missing.png";  // set but not loaded
  EXPECT_FALSE(TimeMapEffect::create(config, nullptr, kW, kH, kCap));
}

// ---- time map images -----------------------------------------------------------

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

TEST(TimeMapImage, EightSixteenBitAndFloatMapsGiveTheSameDelays) {
  test::ScratchDir dir;
  // A horizontal ramp of values k / 255, exact in every format.
  std::vector<float> ramp(static_cast<std::size_t>(kW) * kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) ramp[static_cast<std::size_t>(y) * kW + x] = static_cast<float>(4 * x) / 255.0f;
  }
  write_map(dir.file("map8.png"), kW, kH, OIIO::TypeDesc::UINT8, ramp);
  write_map(dir.file("map16.png"), kW, kH, OIIO::TypeDesc::UINT16, ramp);
  write_map(dir.file("mapf.tif"), kW, kH, OIIO::TypeDesc::FLOAT, ramp);
  const GreyMap m8 = load_map(dir.file("map8.png"));
  const GreyMap m16 = load_map(dir.file("map16.png"));
  const GreyMap mf = load_map(dir.file("mapf.tif"));
  for (const GreyMap* m : {&m8, &m16, &mf}) {
    ASSERT_EQ(m->width, kW);
    ASSERT_EQ(m->height, kH);
    for (std::size_t i = 0; i < ramp.size(); ++i) ASSERT_NEAR(m->values[i], ramp[i], 1e-6) << "value " << i;
  }
  const LiveVolume live = coded_live(kCap);
  TimeMapConfig config;
  config.image = "map";  // any name: the map is passed in
  std::vector<Frame> outs;
  for (const GreyMap* m : {&m8, &m16, &mf}) outs.push_back(render(*time_map(config, kCap, m), live));
  EXPECT_EQ(outs[0].planes[0].pixels, outs[1].planes[0].pixels) << "8-bit vs 16-bit";
  EXPECT_EQ(outs[0].planes[0].pixels, outs[2].planes[0].pixels) << "8-bit vs float";
  expect_delays(outs[0], delays([](int x, int, void*) { return 31.0 * (1.0 - 4.0 * x / 255.0); }));
}

TEST(TimeMapImage, ColourMapsAreReducedToLuma) {
  test::ScratchDir dir;
  const std::string path = dir.file("colour.png");
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path, OIIO::ImageSpec(4, 2, 3, OIIO::TypeDesc::UINT8)));
  std::vector<std::uint8_t> pixels(4 * 2 * 3, 0);
  pixels[0] = 255;   // red
  pixels[4] = 255;   // green
  pixels[8] = 255;   // blue
  pixels[9] = 255;   // white
  pixels[10] = 255;  //
  pixels[11] = 255;  //
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
  ASSERT_TRUE(out->close());
  const GreyMap map = load_map(path);
  ASSERT_EQ(map.values.size(), 8u);
  EXPECT_NEAR(map.values[0], 0.299, 1e-5);
  EXPECT_NEAR(map.values[1], 0.587, 1e-5);
  EXPECT_NEAR(map.values[2], 0.114, 1e-5);
  EXPECT_NEAR(map.values[3], 1.0, 1e-5);
  EXPECT_EQ(map.values[4], 0.0f);
}

TEST(TimeMapImage, AFailedDecodeReleasesItsMemoryClaim) {
  test::ScratchDir dir;
  MemoryBudget budget(std::uint64_t{1} << 30);
  test::write_file(dir.file("empty.png"), "");
  EXPECT_FALSE(load_map_image(dir.file("empty.png"), budget));
  EXPECT_EQ(budget.used(), 0u);

  // A PNG whose header is intact and whose image data is cut off half way:
  // open() succeeds, read_image() fails after the budget was claimed.
  const int side = 256;
  std::vector<float> noise(static_cast<std::size_t>(side) * side);
  std::uint32_t h = 12345;
  for (float& v : noise) {
    h ^= h << 13;  // xorshift32: incompressible
    h ^= h >> 17;
    h ^= h << 5;
    v = static_cast<float>(h & 0xffff) / 65535.0f;
  }
  write_map(dir.file("whole.png"), side, side, OIIO::TypeDesc::UINT16, noise);
  const std::string png = test::read_file(dir.file("whole.png"));
  ASSERT_GT(png.size(), 10000u);
  test::write_file(dir.file("cut.png"), png.substr(0, png.size() / 2));
  {
    auto probe = OIIO::ImageInput::open(dir.file("cut.png"));
    if (!probe) GTEST_SKIP() << "OpenImageIO does not even open the cut PNG: " << OIIO::geterror();
  }
  auto cut = load_map_image(dir.file("cut.png"), budget);
  ASSERT_FALSE(cut) << "a PNG cut in half decoded";
  EXPECT_EQ(budget.used(), 0u) << "load_map_image kept its claim on the budget after failing: " << cut.error().message;
}

TEST(TimeMapImage, GreyNowMeansNoShiftAtMidGrey) {
  test::ScratchDir dir;
  std::vector<float> grey(static_cast<std::size_t>(kW) * kH, 128.0f / 255.0f);
  write_map(dir.file("grey.png"), kW, kH, OIIO::TypeDesc::UINT8, grey);
  const GreyMap mid = load_map(dir.file("grey.png"));
  const LiveVolume live = coded_live(kCap);
  TimeMapConfig config;
  config.image = "grey.png";
  config.polarity = "grey-now";
  EXPECT_TRUE(same_as_age(render(*time_map(config, kCap, &mid), live), live, 0));
  // Darker is older: 64 / 255 is half way to black, half the depth.
  const GreyMap darker = uniform_map(kW, kH, 64.0f / 255.0f);
  expect_delays(render(*time_map(config, kCap, &darker), live), delays([](int, int, void*) { return 15.5; }));
  const GreyMap black = uniform_map(kW, kH, 0.0f);
  EXPECT_TRUE(same_as_age(render(*time_map(config, kCap, &black), live), live, kCap - 1));
  // Lighter would be the future: clamped to now.
  const GreyMap light = uniform_map(kW, kH, 0.9f);
  EXPECT_TRUE(same_as_age(render(*time_map(config, kCap, &light), live), live, 0));
}

TEST(TimeMapImage, StretchAndCentreFits) {
  const LiveVolume live = coded_live(kCap);
  TimeMapConfig config;
  config.image = "small";
  // A black map of half the size: black-oldest = the whole depth.
  const GreyMap black = uniform_map(kW / 2, kH / 2, 0.0f);
  config.fit = "stretch";
  EXPECT_TRUE(same_as_age(render(*time_map(config, kCap, &black), live), live, kCap - 1));
  config.fit = "centre";
  const Frame centred = render(*time_map(config, kCap, &black), live);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const bool inside = x >= kW / 4 && x < kW * 3 / 4 && y >= kH / 4 && y < kH * 3 / 4;
      ASSERT_EQ(at(centred, x, y, 0), inside ? 0 : 248) << "x " << x << " y " << y;
    }
  }
  expect_space_codes(centred);
  // Stretch of a half-black, half-white map: the left of the frame old, the right now.
  GreyMap halves = uniform_map(kW / 2, kH / 2, 0.0f);
  for (int y = 0; y < kH / 2; ++y) {
    for (int x = kW / 4; x < kW / 2; ++x) halves.values[static_cast<std::size_t>(y) * (kW / 2) + x] = 1.0f;
  }
  config.fit = "stretch";
  const Frame stretched = render(*time_map(config, kCap, &halves), live);
  for (int x = 0; x < kW; ++x) {
    // Map column of output x: (x + 0.5) / 2 - 0.5, bilinear between columns 15 and 16.
    const double mx = std::clamp((x + 0.5) / 2.0 - 0.5, 0.0, kW / 2 - 1.0);
    const double v = std::clamp(mx - 15.0, 0.0, 1.0);
    EXPECT_NEAR(at(stretched, x, 7, 0), code_at_delay(31.0 * (1.0 - v)), 0.6) << "x " << x;
  }
}

// ---- planes: the moving square ---------------------------------------------------

constexpr double kSquareX0 = 4.0;
constexpr double kSpeed = 1.0;  // pixels per pushed frame

TEST(Planes, FixedFrontAtAgeZeroIsPassthrough) {
  LiveVolume live = make_live(32, 1, true);
  PlanesConfig config;
  config.front = short_plane(0.0);
  auto effect = planes(config, 32);
  PassthroughEffect passthrough;
  for (int k = 0; k < 40; ++k) {
    live.offer(square_frame(k, kSquareX0, kSpeed));
    const Frame out = render(*effect, live);
    ASSERT_EQ(out.planes[0].pixels, render(passthrough, live).planes[0].pixels) << "frame " << k;
    ASSERT_TRUE(same_as_age(out, live, 0));
  }
}

TEST(Planes, FixedFrontAtAgeFiveShowsTheFrameFivePushesAgo) {
  LiveVolume live = make_live(32, 1, true);
  PlanesConfig config;
  config.front = short_plane(5.0);
  auto effect = planes(config, 32);
  for (int k = 0; k < 20; ++k) {
    live.offer(square_frame(k, kSquareX0, kSpeed));
    const Frame out = render(*effect, live);
    const Frame expected = square_frame(std::max(0, k - 5), kSquareX0, kSpeed);  // prefill: frame 0 before
    ASSERT_EQ(out.planes[0].pixels, expected.planes[0].pixels) << "frame " << k;
  }
}

// Renders `slices` outputs of an interpolate sweep, pushing one new frame of
// the moving square before each; returns the centroids.
std::vector<double> sweep_centroids(double back_age, int slices, int capacity = 32) {
  LiveVolume live = make_live(capacity, 1, false);
  for (int k = 0; k < capacity - 1; ++k) live.offer(square_frame(k, kSquareX0, kSpeed));
  PlanesConfig config;
  config.mode = "interpolate";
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

TEST(Planes, SweepingTwiceAsFastAsTimeReversesThePlayback) {
  const int slices = 12;
  const auto xs = sweep_centroids(2.0 * (slices - 1), slices);
  for (std::size_t n = 1; n < xs.size(); ++n) {
    EXPECT_NEAR(xs[n] - xs[n - 1], -kSpeed, 1e-3) << "output " << n;
  }
  EXPECT_NEAR(test::slope(xs), -kSpeed, 1e-3);
  // Output 0 is the newest frame (31): centroid at its own position.
  EXPECT_NEAR(xs[0], kSquareX0 + kSpeed * 31 + 4.0, 1e-6);
}

TEST(Planes, SweepingAtThreeQuartersOfTimeIsSlowMotionByFour) {
  const int slices = 33;
  const auto xs = sweep_centroids(0.75 * (slices - 1), slices);
  for (std::size_t n = 1; n < xs.size(); ++n) {
    EXPECT_NEAR(xs[n] - xs[n - 1], kSpeed / 4.0, 0.02) << "output " << n;
  }
  EXPECT_NEAR(test::slope(xs), kSpeed / 4.0, 2e-3);
}

TEST(Planes, TiltXShowsDifferentAgesAcrossTheWidth) {
  const LiveVolume live = coded_live(kCap);
  PlanesConfig config;
  config.front = short_plane(8.0, 8.0);  // age 8 at the centre, 4 at the left edge, 12 at the right
  auto effect = planes(config, kCap);
  const Frame out = render(*effect, live);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const double age = 8.0 - 4.0 + 8.0 * (x + 0.5) / kW;
      ASSERT_NEAR(at(out, x, y, 0), code_at_delay(age), 0.51) << "x " << x << " y " << y;
    }
  }
  expect_space_codes(out);
  EXPECT_GT(at(out, 0, 0, 0), at(out, kW - 1, 0, 0));  // the right is older
  // tilt_y: older toward the bottom.
  config.front = short_plane(8.0, 0.0, 6.0);
  auto tilted_y = planes(config, kCap);
  const Frame out_y = render(*tilted_y, live);
  for (int y = 0; y < kH; ++y) {
    ASSERT_NEAR(at(out_y, 9, y, 0), code_at_delay(8.0 - 3.0 + 6.0 * (y + 0.5) / kH), 0.51) << "y " << y;
  }
}

TEST(Planes, FullFormFrameIsTheSameAsTheShortForm) {
  const LiveVolume live = coded_live(kCap);
  PlanesConfig config;
  config.front.short_form = false;
  config.front.origin = {0.0, 0.0, 6.0};  // the frame of age 6
  auto effect = planes(config, kCap);
  EXPECT_TRUE(same_as_age(render(*effect, live), live, 6));
  // A plane spanning the right half of the frame, magnified twice.
  config.front.origin = {0.5, 0.0, 2.0};
  config.front.u = {0.5, 0.0, 0.0};
  auto half = planes(config, kCap);
  const Frame out = render(*half, live);
  for (int x = 0; x < kW; ++x) {
    const double sx = 0.5 * kW - 0.5 + (x + 0.5) * 0.5;  // voxel x sampled
    EXPECT_NEAR(at(out, x, 3, 1), 4.0 * std::clamp(sx, 0.0, kW - 1.0), 0.51) << "x " << x;
    EXPECT_EQ(at(out, x, 3, 0), code_at_delay(2.0));
  }
}

std::vector<int> plane_ages_over(PlaneEffect& effect, const LiveVolume& live, int outputs) {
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

TEST(Planes, ParallelStepsTowardThePastAndCycles) {
  const LiveVolume live = coded_live(kCap);
  PlanesConfig config;
  config.mode = "parallel";
  config.front = short_plane(2.0);
  config.step = 3.0;
  config.slices = 4;
  auto loop = planes(config, kCap);
  EXPECT_EQ(plane_ages_over(*loop, live, 9), (std::vector<int>{2, 5, 8, 11, 2, 5, 8, 11, 2}));
  config.cycle = "ping-pong";
  auto pong = planes(config, kCap);
  EXPECT_EQ(plane_ages_over(*pong, live, 9), (std::vector<int>{2, 5, 8, 11, 8, 5, 2, 5, 8}));
  // The step is animatable.
  *pong->param("step") = 1.0;
  pong->reset();
  EXPECT_EQ(plane_ages_over(*pong, live, 4), (std::vector<int>{2, 3, 4, 5}));
}

TEST(Planes, ExplicitCyclesThroughTheListedPlanes) {
  const LiveVolume live = coded_live(kCap);
  PlanesConfig config;
  config.mode = "explicit";
  config.planes = {short_plane(3.0), short_plane(7.0), short_plane(1.0)};
  auto loop = planes(config, kCap);
  EXPECT_EQ(plane_ages_over(*loop, live, 7), (std::vector<int>{3, 7, 1, 3, 7, 1, 3}));
  config.cycle = "ping-pong";
  auto pong = planes(config, kCap);
  EXPECT_EQ(plane_ages_over(*pong, live, 7), (std::vector<int>{3, 7, 1, 7, 3, 7, 1}));
  pong->reset();
  EXPECT_EQ(plane_ages_over(*pong, live, 2), (std::vector<int>{3, 7}));
}

TEST(Planes, InterpolateThroughListedPlanesIsPiecewise) {
  const LiveVolume live = coded_live(kCap);
  PlanesConfig config;
  config.mode = "interpolate";
  config.front = short_plane(0.0);
  config.planes = {short_plane(10.0)};
  config.back = short_plane(4.0);
  config.slices = 5;  // s = 0, 0.5, 1, 1.5, 2 along two segments
  auto effect = planes(config, kCap);
  EXPECT_EQ(plane_ages_over(*effect, live, 5), (std::vector<int>{0, 5, 10, 7, 4}));
}

TEST(Planes, RejectsUnknownModes) {
  PlanesConfig config;
  config.mode = "spiral";
  EXPECT_FALSE(PlaneEffect::create(config, Interpolation::Linear, kW, kH, kCap));
  config = {};
  config.mode = "explicit";  // without planes
  EXPECT_FALSE(PlaneEffect::create(config, Interpolation::Linear, kW, kH, kCap));
  config = {};
  config.cycle = "bounce";
  EXPECT_FALSE(PlaneEffect::create(config, Interpolation::Linear, kW, kH, kCap));
}

// ---- keyframe tracks ---------------------------------------------------------

Track track(std::vector<std::array<double, 2>> keys, const std::string& ease, const std::string& repeat = "hold") {
  EaseTrack config;
  config.param = "front.age";
  config.keys = std::move(keys);
  config.ease = ease;
  config.repeat = repeat;
  auto t = Track::create(config);
  EXPECT_TRUE(t) << t.error().message;
  return std::move(t.value());
}

TEST(Tracks, EasingsAtKeysAndMidpoints) {
  const std::vector<std::array<double, 2>> keys{{1.0, 10.0}, {3.0, 20.0}, {4.0, 0.0}};
  struct Case {
    const char* ease;
    double quarter;  // value at s = 0.25 of the first segment (t = 1.5)
    double mid;      // at s = 0.5 (t = 2)
  };
  for (const Case& c : {Case{"linear", 12.5, 15.0}, Case{"in", 10.625, 12.5}, Case{"out", 14.375, 17.5},
                        Case{"in-out", 11.5625, 15.0}, Case{"step", 10.0, 10.0}}) {
    SCOPED_TRACE(c.ease);
    const Track t = track(keys, c.ease);
    EXPECT_DOUBLE_EQ(t.at(0.0), 10.0);  // before the first key: the first value
    EXPECT_DOUBLE_EQ(t.at(1.0), 10.0);
    EXPECT_DOUBLE_EQ(t.at(1.5), c.quarter);
    EXPECT_DOUBLE_EQ(t.at(2.0), c.mid);
    EXPECT_DOUBLE_EQ(t.at(3.0), 20.0);  // every key is hit exactly
    EXPECT_DOUBLE_EQ(t.at(4.0), 0.0);
    EXPECT_DOUBLE_EQ(t.at(9.0), 0.0);  // hold
  }
  EXPECT_EQ(track(keys, "linear").param(), "front.age");
}

TEST(Tracks, RepeatHoldLoopPingPong) {
  const std::vector<std::array<double, 2>> keys{{1.0, 0.0}, {3.0, 8.0}};
  const Track hold = track(keys, "linear", "hold");
  const Track loop = track(keys, "linear", "loop");
  const Track pong = track(keys, "linear", "ping-pong");
  EXPECT_DOUBLE_EQ(hold.at(3.5), 8.0);
  EXPECT_DOUBLE_EQ(hold.at(100.0), 8.0);
  // Loop: period 2 s from the first key.
  EXPECT_DOUBLE_EQ(loop.at(3.5), 2.0);
  EXPECT_DOUBLE_EQ(loop.at(4.0), 4.0);
  EXPECT_DOUBLE_EQ(loop.at(5.5), 2.0);
  EXPECT_DOUBLE_EQ(loop.at(0.5), 0.0);  // before the first key
  // Ping-pong: back down, then up again.
  EXPECT_DOUBLE_EQ(pong.at(3.5), 6.0);
  EXPECT_DOUBLE_EQ(pong.at(4.0), 4.0);
  EXPECT_DOUBLE_EQ(pong.at(5.0), 0.0);
  EXPECT_DOUBLE_EQ(pong.at(5.5), 2.0);
  EXPECT_DOUBLE_EQ(pong.at(7.5), 6.0);
  // Continuity at the turn.
  EXPECT_NEAR(pong.at(3.0 - 1e-9), pong.at(3.0 + 1e-9), 1e-6);
}

TEST(Tracks, RejectsBadTracks) {
  EaseTrack config;
  config.param = "gain";
  EXPECT_FALSE(Track::create(config));  // no keys
  config.keys = {{1.0, 0.0}, {1.0, 2.0}};
  EXPECT_FALSE(Track::create(config));  // times not increasing
  config.keys = {{0.0, 0.0}, {1.0, 2.0}};
  config.ease = "bounce";
  EXPECT_FALSE(Track::create(config));
  config.ease = "linear";
  config.repeat = "forever";
  EXPECT_FALSE(Track::create(config));
  config.repeat = "loop";
  EXPECT_TRUE(Track::create(config));
  // A single key is a constant.
  config.keys = {{2.0, 5.0}};
  const Track one = Track::create(config).value();
  EXPECT_DOUBLE_EQ(one.at(0.0), 5.0);
  EXPECT_DOUBLE_EQ(one.at(10.0), 5.0);
}

TEST(Tracks, BoundParameterMovesThePlane) {
  const LiveVolume live = coded_live(kCap);
  PlanesConfig config;
  config.front = short_plane(0.0);
  auto effect = planes(config, kCap);
  double* age = effect->param("front.age");
  ASSERT_NE(age, nullptr);
  EXPECT_EQ(effect->param("nonsense"), nullptr);
  const Track sweep = track(std::vector<std::array<double, 2>>{{0.0, 0.0}, {1.0, 10.0}}, "linear");
  for (const double t : {0.0, 0.3, 0.5, 1.0, 2.0}) {
    *age = sweep.at(t);
    const Frame out = render(*effect, live, 1, t);
    const int expected = static_cast<int>(std::lround(sweep.at(t)));
    EXPECT_TRUE(same_as_age(out, live, expected)) << "t " << t << " age " << *age;
  }
  // tilt_x through its hook: the two sides come from different frames.
  *age = 8.0;
  *effect->param("front.tilt_x") = 8.0;
  const Frame tilted = render(*effect, live);
  EXPECT_NEAR(at(tilted, 0, 0, 0), code_at_delay(4.0 + 0.5 / 8.0), 0.51);
  EXPECT_NEAR(at(tilted, kW - 1, 0, 0), code_at_delay(12.0 - 0.5 / 8.0), 0.51);
  // tilt_y and the back plane's hooks exist too.
  EXPECT_NE(effect->param("front.tilt_y"), nullptr);
  EXPECT_NE(effect->param("back.age"), nullptr);
}

TEST(Tracks, AnimatedBackPlaneChangesTheSweep) {
  const LiveVolume live = coded_live(kCap);
  PlanesConfig config;
  config.mode = "interpolate";
  config.front = short_plane(0.0);
  config.back = short_plane(4.0);
  config.slices = 3;
  auto effect = planes(config, kCap);
  *effect->param("back.age") = 20.0;  // written before the first render
  EXPECT_EQ(plane_ages_over(*effect, live, 3), (std::vector<int>{0, 10, 20}));
}

TEST(Tracks, CurrentPlaneReflectsAParameterWrittenSinceTheLastRender) {
  // plane_effect.h: current_plane() is "the plane the next render() samples".
  const LiveVolume live = coded_live(kCap);
  PlanesConfig config;
  config.front = short_plane(0.0);
  auto effect = planes(config, kCap);
  (void)render(*effect, live);
  *effect->param("front.age") = 5.0;
  const Plane announced = effect->current_plane();
  const Plane expected = voxel_plane(short_plane(5.0), kW, kH, kCap);
  EXPECT_NEAR(announced.origin.z, expected.origin.z, 1e-9)
      << "current_plane() still reports the plane of the previous parameters";
  EXPECT_TRUE(same_as_age(render(*effect, live), live, 5));
}

// ---- Liquid Time ---------------------------------------------------------------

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

TEST(LiquidTime, AVisitorStandingStillSinksWithTheAttackTimeConstant) {
  const LiquidConfig config = liquid_config();
  auto effect = liquid(config);
  const PresenceSnapshot here = visitor_at(0.3f, 0.5f);
  const int steps = static_cast<int>(std::lround(5.0 * config.attack / kDt));
  for (int s = 1; s <= steps; ++s) {
    effect->step(here, kDt);
    const double expected = config.depth * (1.0 - std::exp(-s * kDt / config.attack));
    ASSERT_NEAR(effect->delay_at(0.3, 0.5), expected, 1e-3 * config.depth) << "step " << s;
  }
  EXPECT_NEAR(effect->delay_at(0.3, 0.5), config.depth, 0.01 * config.depth);
  EXPECT_LE(effect->delay_at(0.3, 0.5), config.depth);
  // Far away (beyond the radius from every cell that touches it): exactly 0.
  EXPECT_EQ(effect->delay_at(0.9, 0.9), 0.0);
  EXPECT_EQ(effect->delay_at(0.9, 0.1), 0.0);
  // Cell (1, 3) at (0.3, 0.7) is 8 px away, beyond the 6 px radius (0 up to
  // the rounding of 0.7 into the cell grid).
  EXPECT_LT(effect->delay_at(0.3, 0.7), 1e-9);
  for (int s = 0; s < 200; ++s) effect->step(here, kDt);
  EXPECT_NEAR(effect->delay_at(0.3, 0.5), config.depth, 1e-4);
}

TEST(LiquidTime, FarPixelsAreTheNewestFrameBitForBit) {
  LiveVolume live = make_live(kLCap, 1, false, kLW, kLH);
  for (int k = 0; k < kLCap; ++k) live.offer(coded_frame(k, kLW, kLH, 4));
  auto effect = liquid(liquid_config());
  const PresenceSnapshot here = visitor_at(0.3f, 0.5f);
  Frame out;
  for (int s = 0; s < 60; ++s) out = render(*effect, live, 1, s * kDt, kDt, here);
  const std::uint8_t* newest = live.frame_by_age(0);
  // Right of x = 24 every field cell touching the pixel is farther than the radius.
  for (int y = 0; y < kLH; ++y) {
    for (int x = 24; x < kLW; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * kLW + x) * 3;
      ASSERT_EQ(std::memcmp(out.planes[0].pixels.data() + i, newest + i, 3), 0) << "x " << x << " y " << y;
    }
  }
  // Under the visitor: about `depth` frames old (code 4 per frame).
  const double d = effect->delay_at(12.5 / kLW, 20.5 / kLH);
  EXPECT_GT(d, 25.0);
  EXPECT_NEAR(at(out, 12, 20, 0), 4.0 * (kLCap - 1 - d), 0.6);
  EXPECT_EQ(at(out, 12, 20, 1), 4 * 12);
  EXPECT_EQ(at(out, 12, 20, 2), 5 * 20);
}

TEST(LiquidTime, AfterTheVisitorLeavesTheDelayHealsWithTheRelaxTimeConstant) {
  const LiquidConfig config = liquid_config();
  auto effect = liquid(config);
  const PresenceSnapshot here = visitor_at(0.3f, 0.5f);
  for (int s = 0; s < 100; ++s) effect->step(here, kDt);
  const PresenceSnapshot nobody;
  std::vector<double> logs;
  for (int s = 0; s < 50; ++s) {
    effect->step(nobody, kDt);
    const double d = effect->delay_at(0.3, 0.5);
    ASSERT_GT(d, 0.0);
    logs.push_back(std::log(d));
  }
  const double tau = -kDt / test::slope(logs);
  EXPECT_NEAR(tau, config.relax, 0.03 * config.relax);
  // Also off a cell centre (bilinear between cells): the same time constant.
  auto other = liquid(config);
  for (int s = 0; s < 100; ++s) other->step(here, kDt);
  std::vector<double> off;
  for (int s = 0; s < 50; ++s) {
    other->step(nobody, kDt);
    off.push_back(std::log(other->delay_at(0.33, 0.47)));
  }
  EXPECT_NEAR(-kDt / test::slope(off), config.relax, 0.03 * config.relax);
}

TEST(LiquidTime, ZeroAttackJumpsToTheDepth) {
  LiquidConfig config = liquid_config();
  config.attack = 0.0;
  auto effect = liquid(config);
  effect->step(visitor_at(0.3f, 0.5f), kDt);
  EXPECT_DOUBLE_EQ(effect->delay_at(0.3, 0.5), config.depth);
  // A lighter visitor pushes less deep.
  auto light = liquid(config);
  light->step(visitor_at(0.3f, 0.5f, 0.5f), kDt);
  EXPECT_DOUBLE_EQ(light->delay_at(0.3, 0.5), config.depth * 0.5);
  // The depth is clamped to the buffer.
  config.depth = 500.0;
  auto deep = liquid(config);
  deep->step(visitor_at(0.3f, 0.5f), kDt);
  EXPECT_DOUBLE_EQ(deep->delay_at(0.3, 0.5), kLCap - 1.0);
}

TEST(LiquidTime, DiffusionSpreadsTheDelayBeyondTheRadius) {
  const PresenceSnapshot here = visitor_at(0.3f, 0.5f);
  LiquidConfig config = liquid_config();
  auto still = liquid(config);
  config.diffusion = 0.5;
  auto spreading = liquid(config);
  for (int s = 0; s < 50; ++s) {
    still->step(here, kDt);
    spreading->step(here, kDt);
  }
  // Cell (2, 2) at (0.5, 0.5) is 8 px from the visitor, the radius 6 px.
  EXPECT_EQ(still->delay_at(0.5, 0.5), 0.0);
  EXPECT_GT(spreading->delay_at(0.5, 0.5), 0.1);
  EXPECT_GT(spreading->delay_at(0.7, 0.5), 0.0);
  EXPECT_LT(spreading->delay_at(0.5, 0.5), spreading->delay_at(0.3, 0.5));
}

TEST(LiquidTime, RippleStaysFiniteAndNonNegative) {
  LiquidConfig config = liquid_config();
  config.ripple = 1.0;
  config.diffusion = 0.2;
  config.attack = 0.0;  // sudden pushes ring the most
  auto effect = liquid(config);
  const PresenceSnapshot nobody;
  for (int s = 0; s < 3000; ++s) {
    const bool present = (s / 25) % 3 == 0;
    const float x = 0.2f + 0.6f * static_cast<float>(s % 100) / 100.0f;
    effect->step(present ? visitor_at(x, 0.5f) : nobody, kDt);
    if (s % 50 == 0 || s == 2999) {
      for (int cy = 0; cy < 5; ++cy) {
        for (int cx = 0; cx < 5; ++cx) {
          const double d = effect->delay_at(0.1 + 0.2 * cx, 0.1 + 0.2 * cy);
          ASSERT_TRUE(std::isfinite(d)) << "step " << s;
          ASSERT_GE(d, 0.0) << "step " << s;
          ASSERT_LE(d, kLCap - 1.0) << "step " << s;
        }
      }
    }
  }
}

// The field after `seconds` of a visitor standing at (0.3, 0.5), stepped at dt.
double delay_after(const LiquidConfig& config, double seconds, double dt) {
  auto effect = liquid(config);
  const PresenceSnapshot here = visitor_at(0.3f, 0.5f);
  const int steps = static_cast<int>(std::lround(seconds / dt));
  for (int s = 0; s < steps; ++s) effect->step(here, dt);
  return effect->delay_at(0.3, 0.5);
}

TEST(LiquidTime, TheFieldDoesNotDependOnTheFrameRate) {
  // The dynamics are given in seconds: 1 s of output at 30 or 60 fps must
  // reach the same field (exactly for the relaxation, closely with coupling).
  LiquidConfig config = liquid_config();
  EXPECT_NEAR(delay_after(config, 0.5, 1.0 / 30), delay_after(config, 0.5, 1.0 / 60), 1e-3);
  config.diffusion = 0.1;
  const double d30 = delay_after(config, 1.0, 1.0 / 30);
  EXPECT_NEAR(delay_after(config, 1.0, 1.0 / 60), d30, 0.05 * d30) << "diffusion";
  config.diffusion = 0.0;
  config.ripple = 0.05;
  const double r30 = delay_after(config, 3.0, 1.0 / 30);
  EXPECT_NEAR(delay_after(config, 3.0, 1.0 / 60), r30, 0.05 * r30) << "ripple 0.05";
}

TEST(LiquidTime, RippleRingsButSettlesToTheStandingVisitorsDepth) {
  // A damped wave rings after a push and dies out: a visitor standing still
  // for a while must still take the image under them to (about) `depth`.
  LiquidConfig config = liquid_config();
  const double calm = delay_after(config, 5.0, 1.0 / 30);
  ASSERT_NEAR(calm, config.depth, 1e-3);
  for (const double ripple : {0.05, 0.2}) {
    config.ripple = ripple;
    EXPECT_NEAR(delay_after(config, 5.0, 1.0 / 30), calm, 0.1 * calm) << "ripple " << ripple;
  }
}

TEST(LiquidTime, ResetClearsTheField) {
  LiveVolume live = make_live(kLCap, 1, false, kLW, kLH);
  for (int k = 0; k < kLCap; ++k) live.offer(coded_frame(k, kLW, kLH, 4));
  LiquidConfig config = liquid_config();
  config.ripple = 0.05;  // leaves a velocity field that must be cleared too
  auto effect = liquid(config);
  for (int s = 0; s < 10; ++s) effect->step(visitor_at(0.3f, 0.5f), kDt);
  ASSERT_GT(effect->delay_at(0.3, 0.5), 1.0);
  effect->reset();
  for (int cy = 0; cy < 5; ++cy) {
    for (int cx = 0; cx < 5; ++cx) EXPECT_EQ(effect->delay_at(0.1 + 0.2 * cx, 0.1 + 0.2 * cy), 0.0);
  }
  // Nobody there after the reset: the input passes through untouched (no ringing velocity left).
  for (int s = 0; s < 5; ++s) {
    const Frame out = render(*effect, live, 1, 0.0, kDt, PresenceSnapshot{});
    EXPECT_TRUE(same_as_age(out, live, 0)) << "step " << s;
  }
}

TEST(LiquidTime, ParamsAndBadConfig) {
  auto effect = liquid(liquid_config());
  for (const char* name : {"depth", "radius", "attack", "relax"}) EXPECT_NE(effect->param(name), nullptr) << name;
  EXPECT_EQ(effect->param("gain"), nullptr);
  *effect->param("depth") = 10.0;
  *effect->param("attack") = 0.0;
  effect->step(visitor_at(0.3f, 0.5f), kDt);
  EXPECT_DOUBLE_EQ(effect->delay_at(0.3, 0.5), 10.0);
  LiquidConfig config = liquid_config();
  config.falloff = "cubic";
  EXPECT_FALSE(LiquidTimeEffect::create(config, kLW, kLH, kLCap));
  config = liquid_config();
  config.field_divisor = 0;
  EXPECT_FALSE(LiquidTimeEffect::create(config, kLW, kLH, kLCap));
}

TEST(LiquidTime, FalloffShapes) {
  // Divisor 1: a cell per pixel. A visitor at the centre of pixel (20, 20);
  // pixel (23, 20) is 3 px away = half the 6 px radius.
  LiquidConfig config = liquid_config();
  config.attack = 0.0;
  config.field_divisor = 1;
  const PresenceSnapshot here = visitor_at(20.5f / kLW, 20.5f / kLH);
  struct Case {
    const char* falloff;
    double half;  // presence at r = 0.5
  };
  for (const Case& c : {Case{"smooth", 0.5625}, Case{"linear", 0.5}, Case{"gaussian", std::exp(-0.5)}}) {
    SCOPED_TRACE(c.falloff);
    config.falloff = c.falloff;
    auto effect = liquid(config);
    effect->step(here, kDt);
    EXPECT_NEAR(effect->delay_at(20.5 / kLW, 20.5 / kLH), config.depth, 1e-4);
    EXPECT_NEAR(effect->delay_at(23.5 / kLW, 20.5 / kLH), config.depth * c.half, 1e-4);
    EXPECT_EQ(effect->delay_at(35.5 / kLW, 20.5 / kLH), 0.0);
  }
}

// ---- crossfade, passthrough, fill ------------------------------------------------

TEST(Crossfade, EndsAreExactAndTheMiddleIsTheRoundedMean) {
  Frame a = coded_frame(3);
  Frame b;
  b.allocate(rgb(kW, kH));
  for (std::size_t i = 0; i < b.planes[0].pixels.size(); ++i) {
    b.planes[0].pixels[i] = static_cast<std::uint8_t>((i * 29 + 11) & 255);
  }
  Frame out;
  out.allocate(rgb(kW, kH));
  crossfade(a, b, 0.0, out, 1);
  EXPECT_EQ(out.planes[0].pixels, a.planes[0].pixels);
  crossfade(a, b, 1.0, out, 1);
  EXPECT_EQ(out.planes[0].pixels, b.planes[0].pixels);
  crossfade(a, b, 0.5, out, 1);
  for (std::size_t i = 0; i < out.planes[0].pixels.size(); ++i) {
    const int sum = a.planes[0].pixels[i] + b.planes[0].pixels[i];
    ASSERT_EQ(out.planes[0].pixels[i], (sum + 1) / 2) << "byte " << i;
  }
  // Out of range weights clamp; a quarter is a quarter.
  crossfade(a, b, -1.0, out, 1);
  EXPECT_EQ(out.planes[0].pixels, a.planes[0].pixels);
  crossfade(a, b, 2.0, out, 1);
  EXPECT_EQ(out.planes[0].pixels, b.planes[0].pixels);
  crossfade(a, b, 0.25, out, 1);
  for (std::size_t i = 0; i < out.planes[0].pixels.size(); ++i) {
    const double mix = 0.75 * a.planes[0].pixels[i] + 0.25 * b.planes[0].pixels[i];
    ASSERT_NEAR(out.planes[0].pixels[i], mix, 0.5) << "byte " << i;
  }
  Frame two;
  two.allocate(rgb(kW, kH));
  crossfade(a, b, 0.3, out, 1);
  crossfade(a, b, 0.3, two, 2);
  EXPECT_EQ(out.planes[0].pixels, two.planes[0].pixels);
}

TEST(Crossfade, FillAndPassthrough) {
  Frame out;
  out.allocate(rgb(5, 3));
  fill(out, 1, 2, 3);
  for (std::size_t i = 0; i < out.planes[0].pixels.size(); ++i) {
    EXPECT_EQ(out.planes[0].pixels[i], i % 3 + 1);
  }
  const LiveVolume live = coded_live(8);
  PassthroughEffect passthrough;
  EXPECT_TRUE(same_as_age(render(passthrough, live), live, 0));
}

// ---- determinism ---------------------------------------------------------------

TEST(Determinism, ThreadCountDoesNotChangeTheOutput) {
  // Frames with detail everywhere, so any row or pixel mix-up shows.
  LiveVolume live = make_live(kCap);
  for (int k = 0; k < kCap; ++k) {
    Frame f = square_frame(k, kSquareX0, 1.3, 12, 10);
    for (std::size_t i = 0; i < f.planes[0].pixels.size(); ++i) {
      f.planes[0].pixels[i] = static_cast<std::uint8_t>(f.planes[0].pixels[i] ^ ((i * 13 + i / 192) & 63));
    }
    live.offer(f);
  }
  TimeMapConfig noise;
  noise.generator = "noise";
  noise.noise_scale = 0.2;
  noise.gain = 0.9;
  noise.offset = 0.37;
  for (const int shutter : {1, 3}) {
    noise.shutter = shutter;
    auto tm = time_map(noise, kCap);
    EXPECT_EQ(render(*tm, live, 1).planes[0].pixels, render(*tm, live, 2).planes[0].pixels) << "shutter " << shutter;
  }

  // Liquid Time: two effects fed the same presence, rendered with 1 and 2 threads.
  MemoryBudget budget = MemoryBudget::from_physical_ram();
  LiveVolume big = LiveVolume::create(rgb(kW, kH), {kCap, 1, true}, budget).value();
  LiquidConfig lc;
  lc.depth = 20.0;
  lc.radius = 0.3;
  lc.diffusion = 0.1;
  lc.ripple = 0.3;
  lc.field_divisor = 4;
  auto l1 = LiquidTimeEffect::create(lc, kW, kH, kCap).value();
  auto l2 = LiquidTimeEffect::create(lc, kW, kH, kCap).value();
  for (int k = 0; k < 40; ++k) {
    big.offer(square_frame(k, kSquareX0, 1.0, 10, 15));
    const PresenceSnapshot p = visitor_at(0.2f + 0.01f * static_cast<float>(k), 0.4f);
    const Frame o1 = render(*l1, big, 1, k * kDt, kDt, p);
    const Frame o2 = render(*l2, big, 2, k * kDt, kDt, p);
    ASSERT_EQ(o1.planes[0].pixels, o2.planes[0].pixels) << "frame " << k;
  }

  // Planes: a tilted, interpolated sweep.
  PlanesConfig pc;
  pc.mode = "interpolate";
  pc.front = short_plane(3.0, 7.5, -2.0);
  pc.back = short_plane(20.0, -5.0, 4.0);
  pc.slices = 7;
  auto p1 = planes(pc, kCap);
  auto p2 = planes(pc, kCap);
  for (int n = 0; n < 7; ++n) {
    ASSERT_EQ(render(*p1, live, 1).planes[0].pixels, render(*p2, live, 2).planes[0].pixels) << "slice " << n;
  }
}

}  // namespace
}  // namespace stfx
