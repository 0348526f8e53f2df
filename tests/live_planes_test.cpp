// The planes effect and keyframe tracks, by the physics of a moving square:
// passthrough at age 0, reversal, slow motion, tilts, the modes and cycles.
#include <gtest/gtest.h>

#include "live_fixtures.h"

namespace stfx {
namespace {

using namespace live_test;

TEST(Planes, FixedFrontAtAgeZeroIsPassthrough) {
  LiveRig live = make_live(32, 1, true);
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
  LiveRig live = make_live(32, 1, true);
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
  const LiveRig live = coded_live(kCap);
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
  const LiveRig live = coded_live(kCap);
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

TEST(Planes, ParallelStepsTowardThePastAndCycles) {
  const LiveRig live = coded_live(kCap);
  PlanesConfig config;
  config.mode = PlaneMode::Parallel;
  config.front = short_plane(2.0);
  config.step = 3.0;
  config.slices = 4;
  auto loop = planes(config, kCap);
  EXPECT_EQ(plane_ages_over(*loop, live, 9), (std::vector<int>{2, 5, 8, 11, 2, 5, 8, 11, 2}));
  config.cycle = PlaneCycle::PingPong;
  auto pong = planes(config, kCap);
  EXPECT_EQ(plane_ages_over(*pong, live, 9), (std::vector<int>{2, 5, 8, 11, 8, 5, 2, 5, 8}));
  // The step is animatable.
  *pong->param("step") = 1.0;
  pong->reset();
  EXPECT_EQ(plane_ages_over(*pong, live, 4), (std::vector<int>{2, 3, 4, 5}));
}

TEST(Planes, ExplicitCyclesThroughTheListedPlanes) {
  const LiveRig live = coded_live(kCap);
  PlanesConfig config;
  config.mode = PlaneMode::Explicit;
  config.planes = {short_plane(3.0), short_plane(7.0), short_plane(1.0)};
  auto loop = planes(config, kCap);
  EXPECT_EQ(plane_ages_over(*loop, live, 7), (std::vector<int>{3, 7, 1, 3, 7, 1, 3}));
  config.cycle = PlaneCycle::PingPong;
  auto pong = planes(config, kCap);
  EXPECT_EQ(plane_ages_over(*pong, live, 7), (std::vector<int>{3, 7, 1, 7, 3, 7, 1}));
  pong->reset();
  EXPECT_EQ(plane_ages_over(*pong, live, 2), (std::vector<int>{3, 7}));
}

TEST(Planes, InterpolateThroughListedPlanesIsPiecewise) {
  const LiveRig live = coded_live(kCap);
  PlanesConfig config;
  config.mode = PlaneMode::Interpolate;
  config.front = short_plane(0.0);
  config.planes = {short_plane(10.0)};
  config.back = short_plane(4.0);
  config.slices = 5;  // s = 0, 0.5, 1, 1.5, 2 along two segments
  auto effect = planes(config, kCap);
  EXPECT_EQ(plane_ages_over(*effect, live, 5), (std::vector<int>{0, 5, 10, 7, 4}));
}

TEST(Planes, RejectsExplicitWithoutPlanes) {
  PlanesConfig config;
  config.mode = PlaneMode::Explicit;
  EXPECT_FALSE(PlaneEffect::create(config, Interpolation::Linear, kW, kH, kCap));
  config.planes.push_back(short_plane(3.0));
  EXPECT_TRUE(PlaneEffect::create(config, Interpolation::Linear, kW, kH, kCap));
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
  config.ease = Ease::Linear;
  config.repeat = Repeat::Loop;
  EXPECT_TRUE(Track::create(config));
  // A single key is a constant.
  config.keys = {{2.0, 5.0}};
  const Track one = Track::create(config).value();
  EXPECT_DOUBLE_EQ(one.at(0.0), 5.0);
  EXPECT_DOUBLE_EQ(one.at(10.0), 5.0);
}

TEST(Tracks, BoundParameterMovesThePlane) {
  const LiveRig live = coded_live(kCap);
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
  const LiveRig live = coded_live(kCap);
  PlanesConfig config;
  config.mode = PlaneMode::Interpolate;
  config.front = short_plane(0.0);
  config.back = short_plane(4.0);
  config.slices = 3;
  auto effect = planes(config, kCap);
  *effect->param("back.age") = 20.0;  // written before the first render
  EXPECT_EQ(plane_ages_over(*effect, live, 3), (std::vector<int>{0, 10, 20}));
}

TEST(Tracks, CurrentPlaneReflectsAParameterWrittenSinceTheLastRender) {
  // plane_effect.h: current_plane() is "the plane the next render() samples".
  const LiveRig live = coded_live(kCap);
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

}  // namespace
}  // namespace stfx
