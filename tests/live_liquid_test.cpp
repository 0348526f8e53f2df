// Liquid Time by its physics (attack, exact zero far away, the relax time
// constant, diffusion, ripple), crossfades, and thread-count determinism.
#include <gtest/gtest.h>

#include "live_fixtures.h"

namespace stfx {
namespace {

using namespace live_test;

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
  LiveRig live = make_live(kLCap, 1, false, kLW, kLH);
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
  LiveRig live = make_live(kLCap, 1, false, kLW, kLH);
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
    config.falloff = enum_from<Falloff>(kFalloffs, c.falloff).value();
    auto effect = liquid(config);
    effect->step(here, kDt);
    EXPECT_NEAR(effect->delay_at(20.5 / kLW, 20.5 / kLH), config.depth, 1e-4);
    EXPECT_NEAR(effect->delay_at(23.5 / kLW, 20.5 / kLH), config.depth * c.half, 1e-4);
    EXPECT_EQ(effect->delay_at(35.5 / kLW, 20.5 / kLH), 0.0);
  }
}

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
  const LiveRig live = coded_live(8);
  PassthroughEffect passthrough;
  EXPECT_TRUE(same_as_age(render(passthrough, live), live, 0));
}

TEST(Determinism, ThreadCountDoesNotChangeTheOutput) {
  // Frames with detail everywhere, so any row or pixel mix-up shows.
  LiveRig live = make_live(kCap);
  for (int k = 0; k < kCap; ++k) {
    Frame f = square_frame(k, kSquareX0, 1.3, 12, 10);
    for (std::size_t i = 0; i < f.planes[0].pixels.size(); ++i) {
      f.planes[0].pixels[i] = static_cast<std::uint8_t>(f.planes[0].pixels[i] ^ ((i * 13 + i / 192) & 63));
    }
    live.offer(f);
  }
  TimeMapConfig noise;
  noise.generator = MapGenerator::Noise;
  noise.noise_scale = 0.2;
  noise.gain = 0.9;
  noise.offset = 0.37;
  for (const int shutter : {1, 3}) {
    noise.shutter = shutter;
    auto tm = time_map(noise, kCap);
    EXPECT_EQ(render(*tm, live, 1).planes[0].pixels, render(*tm, live, 2).planes[0].pixels) << "shutter " << shutter;
  }

  // Liquid Time: two effects fed the same presence, rendered with 1 and 2 threads.
  LiveRig big = make_live(kCap, 1, true);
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
  pc.mode = PlaneMode::Interpolate;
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
