// The live visitor effect (freeze, echo, remove) by its physics on a moving
// textured square over a textured background, with the visitor given as the
// square's box (as the tracker gives it), and end to end with the tracker.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>

#include "live/visitor_effect.h"
#include "live_fixtures.h"
#include "presence/tracker.h"

namespace stfx {
namespace {

using namespace live_test;

constexpr int kVW = 128;
constexpr int kVH = 64;
constexpr int kSide = 12;
constexpr int kTop = 26;
constexpr double kFps = 30.0;
constexpr double kStep = 1.0 / kFps;

std::uint8_t background(int x, int y, int c) {
  return static_cast<std::uint8_t>(40 + ((x * 7 + y * 3 + c * 50) % 90));
}
std::uint8_t square_texture(int x, int y, int c) {
  return static_cast<std::uint8_t>(160 + ((x * 5 + y * 11 + c * 30) % 90));
}

// The square's left edge in frame k (absent before `enter` and after `leave`).
struct Walk {
  int enter = 5;
  int leave = 1000;
  int x0 = 8;
  int speed = 4;
  [[nodiscard]] bool present(int k) const { return k >= enter && k < leave; }
  [[nodiscard]] int left(int k) const { return x0 + speed * (k - enter); }
};

Frame scene_frame(const Walk& walk, int k) {
  Frame f;
  f.allocate(rgb(kVW, kVH));
  for (int y = 0; y < kVH; ++y) {
    for (int x = 0; x < kVW; ++x) {
      std::uint8_t* p = f.planes[0].pixels.data() + (static_cast<std::size_t>(y) * kVW + x) * 3;
      const bool inside =
          walk.present(k) && x >= walk.left(k) && x < walk.left(k) + kSide && y >= kTop && y < kTop + kSide;
      // The square's texture moves with it.
      for (int c = 0; c < 3; ++c) p[c] = inside ? square_texture(x - walk.left(k), y - kTop, c) : background(x, y, c);
    }
  }
  return f;
}

PresenceSnapshot visitor_of(const Walk& walk, int k) {
  PresenceSnapshot s;
  if (!walk.present(k)) return s;
  Visitor v;
  v.x = static_cast<float>((walk.left(k) + kSide / 2.0) / kVW);
  v.y = static_cast<float>((kTop + kSide / 2.0) / kVH);
  v.width = static_cast<float>(kSide) / kVW;
  v.height = static_cast<float>(kSide) / kVH;
  v.id = 7;
  s.add(v);
  return s;
}

VisitorEffectConfig base_config(VisitorMode mode) {
  VisitorEffectConfig c;
  c.mode = mode;
  c.margin = 2.0 / kVW;  // 2 px round the square
  c.field_divisor = 2;
  c.attack = 0.0;
  c.relax = 0.5;
  c.after = 0.0;
  c.hold = 100.0;
  return c;
}

struct VisitorRun {
  LiveRig live = make_live(40, 1, false, kVW, kVH);
  std::unique_ptr<VisitorEffect> effect;
  Walk walk;
  std::vector<Frame> inputs;
  Frame out;
  explicit VisitorRun(const VisitorEffectConfig& config, Walk w = {}) : walk(w) {
    auto made = VisitorEffect::create(config, kVW, kVH, live.capacity());
    EXPECT_TRUE(made) << made.error().message;
    effect = std::move(made.value());
  }
  // Renders frame k (its input pushed first).
  const Frame& frame(int k, int threads = 1, const PresenceSnapshot* presence = nullptr) {
    inputs.push_back(scene_frame(walk, k));
    live.offer(inputs.back());
    const PresenceSnapshot here = presence != nullptr ? *presence : visitor_of(walk, k);
    out = render(*effect, live, threads, k * kStep, kStep, here);
    return out;
  }
};

// Largest difference over a box of pixels [x0, x1) x [y0, y1) between the
// output and a function of (x, y, c).
template <typename F>
int worst(const Frame& out, int x0, int y0, int x1, int y1, F expected) {
  int w = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      for (int c = 0; c < 3; ++c) w = std::max(w, std::abs(at(out, x, y, c) - static_cast<int>(expected(x, y, c))));
  return w;
}

// Pixels at least `away` from every box in `boxes` ([x0, x1) on the square's
// rows) equal the input frame k bit for bit.
void expect_live_away_from(const Frame& out, const Frame& input, const std::vector<std::array<int, 2>>& boxes,
                           int away) {
  for (int y = 0; y < kVH; ++y) {
    for (int x = 0; x < kVW; ++x) {
      bool near = false;
      for (const auto& b : boxes) {
        near = near || (x >= b[0] - away && x < b[1] + away && y >= kTop - away && y < kTop + kSide + away);
      }
      if (near) continue;
      for (int c = 0; c < 3; ++c) ASSERT_EQ(at(out, x, y, c), at(input, x, y, c)) << x << "," << y;
    }
  }
}

TEST(VisitorEffect, FreezeLeavesTheSquareAsItWasWhenFirstSeenWhileTheLiveSquareWalksOn) {
  VisitorRun run(base_config(VisitorMode::Freeze));
  const Walk& walk = run.walk;
  for (int k = 0; k <= 20; ++k) run.frame(k);
  const Frame& out = run.out;
  // The statue: the square's frame-5 pixels at its frame-5 place (inside a
  // 2-px eroded square: within 2 levels; here exact).
  const int x5 = walk.left(5);
  EXPECT_LE(worst(out, x5 + 2, kTop + 2, x5 + kSide - 2, kTop + kSide - 2,
                  [&](int x, int y, int c) { return square_texture(x - x5, y - kTop, c); }),
            2);
  // The live square where it is now, unchanged.
  const int x20 = walk.left(20);
  EXPECT_EQ(worst(out, x20, kTop, x20 + kSide, kTop + kSide,
                  [&](int x, int y, int c) { return square_texture(x - x20, y - kTop, c); }),
            0);
  // Everywhere else the newest frame, bit for bit (beyond the statue's margin and one cell).
  expect_live_away_from(out, run.inputs.back(), {{x5, x5 + kSide}}, 5);
}

TEST(VisitorEffect, FreezeTakesAStatueEveryIntervalAndHealsAfterTheHoldWithTheRelaxTimeConstant) {
  VisitorEffectConfig config = base_config(VisitorMode::Freeze);
  config.every = 10 * kStep;
  config.hold = 20 * kStep;
  config.relax = 0.3;
  VisitorRun run(config, Walk{5, 26, 8, 4});  // leaves at 26
  for (int k = 0; k <= 24; ++k) run.frame(k);
  for (int statue : {5, 15}) {
    const int x = run.walk.left(statue);
    EXPECT_LE(worst(run.out, x + 2, kTop + 2, x + kSide - 2, kTop + kSide - 2,
                    [&](int px, int py, int c) { return square_texture(px - x, py - kTop, c); }),
              2)
        << "statue of frame " << statue;
  }
  // Frame 5's statue is held until frame 25, then its opacity heals as exp(-t / relax).
  const double cx = (run.walk.left(5) + kSide / 2.0) / kVW;
  const double cy = (kTop + kSide / 2.0) / kVH;
  EXPECT_DOUBLE_EQ(run.effect->opacity_at(cx, cy), 1.0);
  run.frame(25);
  std::vector<double> logs;
  for (int k = 26; k <= 40; ++k) {
    run.frame(k);
    logs.push_back(std::log(run.effect->opacity_at(cx, cy)));
  }
  EXPECT_NEAR(-kStep / test::slope(logs), config.relax, 0.02 * config.relax);
  // Healed: the newest frame again, bit for bit.
  for (int k = 41; k <= 120; ++k) run.frame(k);
  EXPECT_EQ(run.out.planes[0].pixels, run.inputs.back().planes[0].pixels);
}

TEST(VisitorEffect, EchoShowsFadingCopiesWhereTheSquareWasDFramesApartAndTheLiveSquareOnTop) {
  VisitorEffectConfig config = base_config(VisitorMode::Echo);
  config.copies = 2;
  config.spacing = 4;
  // A place a copy left heals within 3 frames: the copies alone are
  // compared (the trails' healing is the next test's).
  config.relax = 0.01;
  VisitorRun run(config);
  const Walk& walk = run.walk;
  for (int k = 0; k <= 20; ++k) run.frame(k);
  const Frame& out = run.out;
  const Frame& now = run.inputs.back();
  // Copy j: the square of frame 20 - 4 j at its place then, at opacity (3 - j) / 3.
  for (int j = 1; j <= 2; ++j) {
    const int then = 20 - 4 * j;
    const int x = walk.left(then);
    const int a = static_cast<int>((3.0 - j) / 3.0 * 256.0 + 0.5);
    EXPECT_LE(worst(out, x + 2, kTop + 2, x + kSide - 2, kTop + kSide - 2,
                    [&](int px, int py, int c) {
                      const int live = at(now, px, py, c);
                      return (live * (256 - a) + square_texture(px - x, py - kTop, c) * a + 128) >> 8;
                    }),
              1)
        << "copy " << j;
  }
  const int x20 = walk.left(20);
  EXPECT_EQ(worst(out, x20, kTop, x20 + kSide, kTop + kSide,
                  [&](int x, int y, int c) { return square_texture(x - x20, y - kTop, c); }),
            0);
  // Elsewhere the newest frame, but for the places copy 2 left in the last 3
  // frames (healing).
  expect_live_away_from(out, now, {{walk.left(9), walk.left(16) + kSide}}, 5);
}

TEST(VisitorEffect, EchoHealsAfterTheVisitorLeaves) {
  VisitorEffectConfig config = base_config(VisitorMode::Echo);
  config.copies = 2;
  config.spacing = 4;
  VisitorRun run(config, Walk{5, 21, 8, 4});
  for (int k = 0; k <= 20; ++k) run.frame(k);
  // Once gone, the copies run out of history after 8 frames and then fade.
  for (int k = 21; k <= 29; ++k) run.frame(k);
  const double cx = (run.walk.left(20) + kSide / 2.0) / kVW;
  const double cy = (kTop + kSide / 2.0) / kVH;
  const double start = run.effect->opacity_at(cx, cy);
  EXPECT_GT(start, 0.05);
  for (int k = 30; k <= 45; ++k) run.frame(k);
  EXPECT_NEAR(run.effect->opacity_at(cx, cy), start * std::exp(-16 * kStep / config.relax), 0.02);
  for (int k = 46; k <= 150; ++k) run.frame(k);
  EXPECT_EQ(run.out.planes[0].pixels, run.inputs.back().planes[0].pixels);
}

TEST(VisitorEffect, RemoveShowsTheBackgroundWhereTheSquareIsAndHealsAfterItLeaves) {
  VisitorEffectConfig config = base_config(VisitorMode::Remove);
  VisitorRun run(config, Walk{5, 25, 8, 4});
  for (int k = 0; k <= 24; ++k) {
    const Frame& out = run.frame(k);
    if (!run.walk.present(k)) continue;
    const int x = run.walk.left(k);
    // The square's place shows the true background (within 3 levels; exact here).
    ASSERT_LE(worst(out, x, kTop, x + kSide, kTop + kSide, background), 3) << "frame " << k;
    expect_live_away_from(out, run.inputs.back(), {{x, x + kSide}}, 7);
  }
  // Gone: the held plate fades into the live image with the relax time constant.
  const double cx = (run.walk.left(24) + kSide / 2.0) / kVW;
  const double cy = (kTop + kSide / 2.0) / kVH;
  std::vector<double> logs;
  for (int k = 25; k <= 40; ++k) {
    run.frame(k);
    logs.push_back(std::log(run.effect->opacity_at(cx, cy)));
  }
  EXPECT_NEAR(-kStep / test::slope(logs), config.relax, 0.02 * config.relax);
  for (int k = 41; k <= 120; ++k) run.frame(k);
  EXPECT_EQ(run.out.planes[0].pixels, run.inputs.back().planes[0].pixels);
}

TEST(VisitorEffect, RemoveWithAPointVisitorUsesTheConfiguredSize) {
  VisitorEffectConfig config = base_config(VisitorMode::Remove);
  config.size = 16.0 / kVW;  // 16 px wide
  config.aspect = 1.0;
  VisitorRun run(config);
  for (int k = 0; k <= 15; ++k) {
    PresenceSnapshot point = visitor_of(run.walk, k);
    if (point.count == 1) point.visitors[0].width = point.visitors[0].height = 0.0f;
    run.frame(k, 1, &point);
  }
  const int x = run.walk.left(15);
  EXPECT_LE(worst(run.out, x, kTop, x + kSide, kTop + kSide, background), 3);
}

TEST(VisitorEffect, EveryModeIsTheSameOnOneAndTwoThreadsAndResetForgetsEverything) {
  for (VisitorMode mode : {VisitorMode::Freeze, VisitorMode::Echo, VisitorMode::Remove}) {
    VisitorEffectConfig config = base_config(mode);
    config.field_divisor = 3;  // bilinear weights off the cell grid
    config.attack = 0.1;
    VisitorRun one(config);
    VisitorRun two(config);
    for (int k = 0; k <= 18; ++k) {
      one.frame(k, 1);
      two.frame(k, 2);
      ASSERT_EQ(one.out.planes[0].pixels, two.out.planes[0].pixels) << static_cast<int>(mode) << " frame " << k;
    }
    one.effect->reset();
    const PresenceSnapshot nobody;
    one.frame(19, 1, &nobody);
    EXPECT_EQ(one.out.planes[0].pixels, one.inputs.back().planes[0].pixels) << static_cast<int>(mode);
  }
}

// A misbehaving presence source (positions not a number, infinite or far
// outside, a box size not a number) neither crashes the effect nor paints
// anything.
TEST(VisitorEffect, HostileVisitorPositionsPaintNothing) {
  for (VisitorMode mode : {VisitorMode::Freeze, VisitorMode::Echo, VisitorMode::Remove}) {
    VisitorRun run(base_config(mode));
    PresenceSnapshot hostile;
    Visitor v;
    v.x = std::nanf("");
    v.y = 0.5f;
    hostile.add(v);
    v.x = 1e30f;
    v.y = -1e30f;
    hostile.add(v);
    v.x = -5.0f;  // off the frame, a box of no number's size
    v.y = std::numeric_limits<float>::infinity();
    v.width = std::nanf("");
    v.height = 1e-30f;
    hostile.add(v);
    for (int k = 0; k <= 12; ++k) run.frame(k, 2, &hostile);
    EXPECT_EQ(run.out.planes[0].pixels, run.inputs.back().planes[0].pixels) << static_cast<int>(mode);
  }
}

TEST(VisitorEffect, AnEchoLongerThanTheBufferIsRefused) {
  VisitorEffectConfig config = base_config(VisitorMode::Echo);
  config.copies = 5;
  config.spacing = 8;
  auto made = VisitorEffect::create(config, kVW, kVH, 40);
  ASSERT_FALSE(made);
  EXPECT_EQ(made.error().kind, ErrorKind::BadInput);
  EXPECT_NE(made.error().message.find("copies * spacing = 40"), std::string::npos) << made.error().message;
}

// End to end: the tracker's blob is the object. Its box follows the square
// and removing it shows the background.
TEST(VisitorEffect, TheTrackersBlobIsRemovedEndToEnd) {
  TrackerConfig tracker_config;
  tracker_config.scale = 0.5;
  tracker_config.smoothing = 0.0;
  tracker_config.min_area = 0.005;
  auto tracker = make_tracker_presence(tracker_config);
  ASSERT_TRUE(tracker) << tracker.error().message;
  VisitorEffectConfig config = base_config(VisitorMode::Remove);
  config.margin = 4.0 / kVW;
  Walk walk{40, 1000, 8, 2};
  VisitorRun run(config, walk);
  PresenceSnapshot seen;
  int checked = 0;
  for (int k = 0; k < 70; ++k) {
    const Frame input = scene_frame(walk, k);
    (*tracker)->on_frame(input, k * kStep);
    (*tracker)->current(k * kStep, seen);
    run.frame(k, 1, &seen);
    if (k < 50) continue;
    ASSERT_EQ(seen.count, 1u) << "frame " << k;
    EXPECT_NEAR(seen.visitors[0].width * kVW, kSide, 3.0) << "frame " << k;
    EXPECT_NEAR(seen.visitors[0].height * kVH, kSide, 3.0) << "frame " << k;
    const int x = walk.left(k);
    EXPECT_LE(worst(run.out, x, kTop, x + kSide, kTop + kSide, background), 3) << "frame " << k;
    ++checked;
  }
  EXPECT_EQ(checked, 20);
}

}  // namespace
}  // namespace stfx
