// The controller (runtime/control/controller.h) and the piece's schedule
// handling (runtime/control/piece.h): the timeline switches scenes exactly at
// the configured times, crossfades linearly, keeps the incoming scene's time
// running across the switch, restarts instances, holds with loop = false,
// never restarts a single scene, and shuffles deterministically (a permutation
// per cycle, never fading a scene into itself); the schedule's opening hours,
// wrapped ranges and days; the piece showing black or the idle scene when
// closed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "control/config.h"
#include "control/controller.h"
#include "control/piece.h"
#include "software/software_renderer.h"

namespace stfx {
namespace {

constexpr double kEps = 1e-9;

SceneConfig scene(const std::string& name, double duration, double transition) {
  SceneConfig s;
  s.name = name;
  s.duration = duration;
  s.transition = transition;
  return s;
}

Config playlist(const std::vector<std::pair<double, double>>& scenes, bool loop = true) {
  Config c;
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    c.scenes.push_back(scene("s" + std::to_string(k), scenes[k].first, scenes[k].second));
  }
  c.playlist.loop = loop;
  return c;
}

Timeline timeline_of(const Config& config) {
  auto t = Timeline::create(config);
  EXPECT_TRUE(t) << t.error().message;
  return std::move(t.value());
}

constexpr double kHour = 3600.0;
LocalTime at(int weekday, int hour, int minute = 0, int second = 0) {
  return {weekday, hour * kHour + minute * 60.0 + second};
}

// ---- Timeline: switching and crossfades ---------------------------------------

TEST(Timeline, ScenesSwitchExactlyAtTheirDurationsWithoutTransitions) {
  Timeline t = timeline_of(playlist({{2.0, 0.0}, {3.0, 0.0}, {1.0, 0.0}}));
  const std::vector<std::pair<double, int>> expected = {{0.0, 0}, {1.99, 0}, {2.0, 1}, {4.99, 1}, {5.0, 2}, {5.99, 2},
                                                        {6.0, 0}, {7.99, 0}, {8.0, 1}, {11.0, 2}, {12.0, 0}};
  for (const auto& [seconds, index] : expected) {
    const TimelinePoint p = t.at(seconds);
    EXPECT_EQ(p.scene, index) << "at " << seconds;
    EXPECT_EQ(p.next, -1) << "at " << seconds;
    EXPECT_EQ(p.weight, 0.0) << "at " << seconds;
  }
  EXPECT_NEAR(t.at(1.99).scene_time, 1.99, kEps);
  EXPECT_NEAR(t.at(2.0).scene_time, 0.0, kEps);
  EXPECT_NEAR(t.at(4.99).scene_time, 2.99, kEps);
  EXPECT_NEAR(t.at(5.0).scene_time, 0.0, kEps);
  EXPECT_NEAR(t.at(6.0).scene_time, 0.0, kEps);
  EXPECT_NEAR(t.at(7.5).scene_time, 1.5, kEps);
}

TEST(Timeline, CrossfadeWeightsAreLinearOverTheTransition) {
  // Durations 2, 3, 1 s; transitions 0.5, 1, 0.5 s (fades at 1.5-2, 4-5, 5.5-6).
  Timeline t = timeline_of(playlist({{2.0, 0.5}, {3.0, 1.0}, {1.0, 0.5}}));

  TimelinePoint p = t.at(1.49);
  EXPECT_EQ(p.scene, 0);
  EXPECT_EQ(p.next, -1);
  p = t.at(1.5);  // the fade's start
  EXPECT_EQ(p.scene, 0);
  EXPECT_EQ(p.next, 1);
  EXPECT_NEAR(p.weight, 0.0, kEps);
  EXPECT_NEAR(p.next_time, 0.0, kEps);
  p = t.at(1.75);  // midway
  EXPECT_EQ(p.next, 1);
  EXPECT_NEAR(p.weight, 0.5, kEps);
  EXPECT_NEAR(p.next_time, 0.25, kEps);
  p = t.at(1.875);
  EXPECT_NEAR(p.weight, 0.75, kEps);
  EXPECT_NEAR(p.next_time, 0.375, kEps);
  p = t.at(1.99);
  EXPECT_EQ(p.scene, 0);
  EXPECT_NEAR(p.weight, 0.98, 1e-9);
  EXPECT_NEAR(p.scene_time, 1.99, kEps);

  p = t.at(3.99);
  EXPECT_EQ(p.scene, 1);
  EXPECT_EQ(p.next, -1);
  p = t.at(4.0);
  EXPECT_EQ(p.next, 2);
  EXPECT_NEAR(p.weight, 0.0, kEps);
  p = t.at(4.5);
  EXPECT_EQ(p.scene, 1);
  EXPECT_EQ(p.next, 2);
  EXPECT_NEAR(p.weight, 0.5, kEps);
  EXPECT_NEAR(p.next_time, 0.5, kEps);
  p = t.at(4.99);
  EXPECT_EQ(p.scene, 1);

  p = t.at(5.75);  // the last scene fades into the first of the next cycle
  EXPECT_EQ(p.scene, 2);
  EXPECT_EQ(p.next, 0);
  EXPECT_NEAR(p.weight, 0.5, kEps);
  EXPECT_NEAR(p.next_time, 0.25, kEps);
}

TEST(Timeline, TheIncomingSceneKeepsItsTimeAcrossTheSwitch) {
  Timeline t = timeline_of(playlist({{2.0, 0.5}, {3.0, 1.0}, {1.0, 0.5}}));
  // scene_time = local - begin + the previous scene's transition.
  TimelinePoint p = t.at(2.0);
  EXPECT_EQ(p.scene, 1);
  EXPECT_NEAR(p.scene_time, 0.5, kEps);
  p = t.at(3.0);
  EXPECT_NEAR(p.scene_time, 1.5, kEps);
  p = t.at(5.0);
  EXPECT_EQ(p.scene, 2);
  EXPECT_NEAR(p.scene_time, 1.0, kEps);
  p = t.at(6.0);  // looped back: the first scene faded in during the last one's transition
  EXPECT_EQ(p.scene, 0);
  EXPECT_NEAR(p.scene_time, 0.5, kEps);
  p = t.at(7.0);
  EXPECT_NEAR(p.scene_time, 1.5, kEps);
  // The very first scene had no fade-in.
  EXPECT_NEAR(t.at(0.0).scene_time, 0.0, kEps);
  EXPECT_NEAR(t.at(1.0).scene_time, 1.0, kEps);
}

// Sweeps the timeline and checks that every instance's time advances exactly
// with the run time, whether it is reported as `next` (fading in) or as the
// current scene, and that its scene never changes.
TEST(Timeline, EveryInstanceRunsContinuouslyFromItsFadeInToItsEnd) {
  Timeline t = timeline_of(playlist({{2.0, 0.5}, {3.0, 1.0}, {1.0, 0.5}, {1.5, 0.0}}));
  struct Seen {
    int scene;
    double start;  // run time at which its scene time was 0
  };
  std::map<std::int64_t, Seen> instances;
  auto check = [&](std::int64_t instance, int scene, double scene_time, double now) {
    const double start = now - scene_time;
    auto [it, fresh] = instances.emplace(instance, Seen{scene, start});
    if (!fresh) {
      EXPECT_EQ(it->second.scene, scene) << "instance " << instance << " at " << now;
      EXPECT_NEAR(it->second.start, start, 1e-9) << "instance " << instance << " at " << now;
    }
  };
  std::int64_t last_instance = -1;
  for (int k = 0; k <= 3000; ++k) {
    const double now = k * 0.01;
    const TimelinePoint p = t.at(now);
    check(p.instance, p.scene, p.scene_time, now);
    if (p.next >= 0) {
      EXPECT_EQ(p.next_instance, p.instance + 1);
      EXPECT_GE(p.weight, 0.0);
      EXPECT_LE(p.weight, 1.0);
      check(p.next_instance, p.next, p.next_time, now);
    }
    EXPECT_GE(p.instance, last_instance) << "at " << now;
    last_instance = p.instance;
  }
  // 30 s of a 8 s cycle of 4 scenes: instances 0 .. 15 (the 16th fading in or not).
  EXPECT_GE(instances.size(), 15U);
}

TEST(Timeline, TheInstanceChangesOnEveryStartAndRestart) {
  Timeline t = timeline_of(playlist({{2.0, 0.0}, {3.0, 0.0}, {1.0, 0.0}}));
  EXPECT_EQ(t.at(0.0).instance, t.at(1.99).instance);
  std::vector<std::int64_t> seen;
  for (double s : {0.0, 2.0, 5.0, 6.0, 8.0, 11.0, 12.0}) seen.push_back(t.at(s).instance);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_NE(seen[i], seen[i - 1]);
  std::vector<std::int64_t> sorted = seen;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_TRUE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end()) << "an instance repeated";
  // The same scene, a cycle apart, is a new instance.
  EXPECT_EQ(t.at(0.5).scene, t.at(6.5).scene);
  EXPECT_NE(t.at(0.5).instance, t.at(6.5).instance);
}

TEST(Timeline, WithoutLoopTheLastSceneHoldsForeverWithoutFading) {
  Timeline t = timeline_of(playlist({{2.0, 0.5}, {3.0, 1.0}, {1.0, 0.5}}, /*loop=*/false));
  TimelinePoint p = t.at(1.75);  // earlier fades still happen
  EXPECT_EQ(p.next, 1);
  EXPECT_NEAR(p.weight, 0.5, kEps);
  p = t.at(5.75);  // the last scene's transition: nothing to fade into
  EXPECT_EQ(p.scene, 2);
  EXPECT_EQ(p.next, -1);
  EXPECT_EQ(p.weight, 0.0);
  const std::int64_t instance = p.instance;
  for (double s : {6.0, 6.5, 12.0, 100.0, 10000.0}) {
    p = t.at(s);
    EXPECT_EQ(p.scene, 2) << "at " << s;
    EXPECT_EQ(p.next, -1) << "at " << s;
    EXPECT_EQ(p.weight, 0.0) << "at " << s;
    EXPECT_EQ(p.instance, instance) << "at " << s;
    EXPECT_NEAR(p.scene_time, s - 5.0 + 1.0, 1e-6) << "at " << s;  // started fading in at 4 s
  }
}

// What comes next, for the status page: the following scene of the playlist
// (the first again when it loops) and the seconds until it fades in.
TEST(Timeline, SaysWhichSceneComesNextAndWhen) {
  Timeline t = timeline_of(playlist({{2.0, 0.5}, {3.0, 1.0}, {1.0, 0.0}}));
  TimelinePoint p = t.at(0.5);
  EXPECT_EQ(p.upcoming, 1);
  EXPECT_NEAR(p.upcoming_in, 1.0, kEps);  // fades in from 1.5 s
  p = t.at(1.75);
  EXPECT_EQ(p.upcoming, 1);
  EXPECT_EQ(p.upcoming_in, 0.0);  // fading in now
  p = t.at(3.0);
  EXPECT_EQ(p.upcoming, 2);
  EXPECT_NEAR(p.upcoming_in, 1.0, kEps);  // from 4 s
  p = t.at(5.5);
  EXPECT_EQ(p.upcoming, 0);  // the loop starts again
  EXPECT_NEAR(p.upcoming_in, 0.5, kEps);
  Timeline once = timeline_of(playlist({{2.0, 0.0}, {3.0, 0.0}}, /*loop=*/false));
  EXPECT_EQ(once.at(3.0).upcoming, -1) << "the last scene of a playlist that does not loop";
  Timeline single = timeline_of(playlist({{2.0, 0.0}}));
  EXPECT_EQ(single.at(1.0).upcoming, -1);
}

TEST(Timeline, ASingleSceneNeverRestarts) {
  for (bool loop : {true, false}) {
    Timeline t = timeline_of(playlist({{2.0, 1.0}}, loop));
    for (double s : {0.0, 0.5, 1.0, 1.5, 1.99, 2.0, 2.5, 4.0, 100.25, 86400.0}) {
      const TimelinePoint p = t.at(s);
      EXPECT_EQ(p.scene, 0);
      EXPECT_DOUBLE_EQ(p.scene_time, s);
      EXPECT_EQ(p.instance, 0) << "at " << s;
      EXPECT_EQ(p.next, -1) << "at " << s;
      EXPECT_EQ(p.weight, 0.0) << "at " << s;
    }
  }
}

TEST(Timeline, RefusesAConfigWithoutScenes) {
  Config c;
  EXPECT_FALSE(Timeline::create(c));
}

// ---- Timeline: shuffle -----------------------------------------------------------

constexpr int kShuffled = 5;

Config shuffled(std::uint32_t seed, double transition) {
  Config c;
  for (int k = 0; k < kShuffled; ++k) c.scenes.push_back(scene("s" + std::to_string(k), 1.0, transition));
  c.playlist.order = PlaylistOrder::Shuffle;
  c.playlist.seed = seed;
  return c;
}

// The scenes of cycle `cycle` in play order (every scene 1 s long).
std::vector<int> order_of(Timeline& t, int cycle) {
  std::vector<int> order;
  for (int k = 0; k < kShuffled; ++k) order.push_back(t.at(cycle * kShuffled + k + 0.25).scene);
  return order;
}

TEST(Timeline, ShuffleIsTheSameForTheSameSeedAndAPermutationPerCycle) {
  Timeline a = timeline_of(shuffled(42, 0.0));
  Timeline b = timeline_of(shuffled(42, 0.0));
  constexpr int kCycles = 300;
  std::vector<std::vector<int>> orders;
  for (int c = 0; c < kCycles; ++c) {
    orders.push_back(order_of(a, c));
    EXPECT_EQ(orders.back(), order_of(b, c)) << "cycle " << c;
    std::vector<int> sorted = orders.back();
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, (std::vector<int>{0, 1, 2, 3, 4})) << "cycle " << c << " is not a permutation";
  }
  // Asked in another order (backwards, jumping), a cycle's order is the same.
  Timeline c = timeline_of(shuffled(42, 0.0));
  for (int k = kCycles - 1; k >= 0; k -= 7) EXPECT_EQ(order_of(c, k), orders[static_cast<std::size_t>(k)]);
  // A second run of the same timeline object gives the same orders again.
  for (int k = 0; k < kCycles; k += 13) EXPECT_EQ(order_of(a, k), orders[static_cast<std::size_t>(k)]);

  // Cycles differ (it does shuffle), and more than two orders occur.
  std::vector<std::vector<int>> distinct = orders;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  EXPECT_GT(distinct.size(), 10U);
  // Another seed gives other orders.
  Timeline other = timeline_of(shuffled(43, 0.0));
  int same = 0;
  for (int k = 0; k < 50; ++k) same += order_of(other, k) == orders[static_cast<std::size_t>(k)] ? 1 : 0;
  EXPECT_LT(same, 50);
}

TEST(Timeline, ShuffleNeverStartsACycleWithTheSceneThePreviousEndedOn) {
  for (std::uint32_t seed : {1U, 2U, 7U, 42U, 12345U, 4294967295U}) {
    Timeline t = timeline_of(shuffled(seed, 0.0));
    std::vector<int> previous = order_of(t, 0);
    for (int c = 1; c < 400; ++c) {
      const std::vector<int> order = order_of(t, c);
      EXPECT_NE(order.front(), previous.back()) << "seed " << seed << " cycle " << c;
      previous = order;
    }
  }
}

TEST(Timeline, ShuffleFadesIntoTheNextCyclesFirstSceneAndNeverIntoItself) {
  Timeline t = timeline_of(shuffled(9, 0.5));
  Timeline probe = timeline_of(shuffled(9, 0.5));
  for (int c = 0; c < 200; ++c) {
    for (int k = 0; k < kShuffled; ++k) {
      const double fade = c * kShuffled + k + 0.75;  // inside scene k's transition
      const TimelinePoint p = t.at(fade);
      ASSERT_GE(p.next, 0) << "at " << fade;
      EXPECT_NE(p.next, p.scene) << "at " << fade;
      EXPECT_NEAR(p.weight, 0.5, kEps);
      const TimelinePoint after = probe.at(c * kShuffled + k + 1.25);
      EXPECT_EQ(after.scene, p.next) << "at " << fade;
      EXPECT_EQ(after.instance, p.next_instance) << "at " << fade;
      EXPECT_NEAR(after.scene_time, p.next_time + 0.5, 1e-9);
    }
  }
}

// ---- Schedule -------------------------------------------------------------------

Schedule schedule_of(std::vector<std::string> open, std::vector<std::string> days = {}) {
  ScheduleConfig c;
  c.open = std::move(open);
  c.days = std::move(days);
  auto s = Schedule::create(c);
  EXPECT_TRUE(s) << s.error().message;
  return s ? *s : Schedule{};
}

TEST(Schedule, OpenInsideTheRangeAndClosedAtItsEndAndBefore) {
  const Schedule s = schedule_of({"10:00-18:00"});
  for (int day = 0; day < 7; ++day) {
    EXPECT_FALSE(s.is_open(at(day, 0)));
    EXPECT_FALSE(s.is_open(at(day, 9, 59, 59)));
    EXPECT_TRUE(s.is_open(at(day, 10)));
    EXPECT_TRUE(s.is_open(at(day, 12, 30)));
    EXPECT_TRUE(s.is_open(at(day, 17, 59, 59)));
    EXPECT_FALSE(s.is_open(at(day, 18)));
    EXPECT_FALSE(s.is_open(at(day, 23, 59, 59)));
  }
  EXPECT_TRUE(s.is_open({0, 17 * kHour + 59 * 60 + 59.999}));
  EXPECT_FALSE(s.is_open({0, 10 * kHour - 0.001}));
}

TEST(Schedule, SeveralRanges) {
  const Schedule s = schedule_of({"10:00-12:00", "14:30-16:00"});
  EXPECT_TRUE(s.is_open(at(2, 11)));
  EXPECT_FALSE(s.is_open(at(2, 12)));
  EXPECT_FALSE(s.is_open(at(2, 14, 29)));
  EXPECT_TRUE(s.is_open(at(2, 14, 30)));
  EXPECT_FALSE(s.is_open(at(2, 16)));
}

TEST(Schedule, ARangeMayWrapPastMidnight) {
  const Schedule s = schedule_of({"20:00-02:00"});
  EXPECT_FALSE(s.is_open(at(0, 19, 59)));
  EXPECT_TRUE(s.is_open(at(0, 20)));
  EXPECT_TRUE(s.is_open(at(0, 23)));
  EXPECT_TRUE(s.is_open(at(0, 23, 59, 59)));
  EXPECT_TRUE(s.is_open(at(1, 0)));  // the next day
  EXPECT_TRUE(s.is_open(at(1, 1)));
  EXPECT_TRUE(s.is_open(at(1, 1, 59, 59)));
  EXPECT_FALSE(s.is_open(at(1, 2)));
  EXPECT_FALSE(s.is_open(at(1, 12)));
  // Sunday night into Monday morning wraps the week too.
  EXPECT_TRUE(s.is_open(at(6, 23)));
  EXPECT_TRUE(s.is_open(at(0, 1)));
}

TEST(Schedule, TheEndMayBeMidnight) {
  const Schedule s = schedule_of({"18:00-24:00"});
  EXPECT_TRUE(s.is_open(at(3, 23, 59, 59)));
  EXPECT_FALSE(s.is_open(at(4, 0)));
  EXPECT_FALSE(s.is_open(at(3, 17, 59)));
}

TEST(Schedule, DaysFilterAndTheMorningOfAWrappedRangeBelongsToThePreviousDay) {
  // Fridays only (4), 20:00 to 02:00.
  const Schedule s = schedule_of({"20:00-02:00"}, {"fri"});
  EXPECT_TRUE(s.is_open(at(4, 22)));   // Friday evening
  EXPECT_TRUE(s.is_open(at(5, 1)));    // Saturday 01:00: Friday's opening
  EXPECT_FALSE(s.is_open(at(5, 2)));   // Saturday 02:00
  EXPECT_FALSE(s.is_open(at(5, 22)));  // Saturday evening: closed
  EXPECT_FALSE(s.is_open(at(4, 1)));   // Friday 01:00 would be Thursday's opening
  EXPECT_FALSE(s.is_open(at(3, 22)));

  // Sunday's night ends on Monday morning.
  const Schedule sunday = schedule_of({"20:00-02:00"}, {"sun"});
  EXPECT_TRUE(sunday.is_open(at(0, 1)));
  EXPECT_FALSE(sunday.is_open(at(6, 1)));

  const Schedule weekdays = schedule_of({"10:00-18:00"}, {"tue", "wed"});
  EXPECT_FALSE(weekdays.is_open(at(0, 12)));
  EXPECT_TRUE(weekdays.is_open(at(1, 12)));
  EXPECT_TRUE(weekdays.is_open(at(2, 12)));
  EXPECT_FALSE(weekdays.is_open(at(3, 12)));
  EXPECT_FALSE(weekdays.is_open(at(6, 12)));
}

TEST(Schedule, AnEmptyOpenListIsAlwaysOpenOnItsDays) {
  const Schedule always = schedule_of({});
  for (int day = 0; day < 7; ++day) {
    for (int hour = 0; hour < 24; hour += 3) EXPECT_TRUE(always.is_open(at(day, hour, 17)));
  }
  const Schedule mondays = schedule_of({}, {"mon"});
  EXPECT_TRUE(mondays.is_open(at(0, 3)));
  EXPECT_FALSE(mondays.is_open(at(1, 3)));
}

TEST(Schedule, BadStringsAreRejected) {
  for (const std::string bad : {"", "10:00", "10-18", "10:00-", "-18:00", "25:00-26:00", "10:60-11:00", "10:00-18:61",
                                "10:00-18:00x", "ab:cd-ef:gh", "10:00-11:00-12:00", "24:01-02:00", "10.00-18.00"}) {
    ScheduleConfig c;
    c.open = {bad};
    EXPECT_FALSE(Schedule::create(c)) << "accepted \"" << bad << "\"";
  }
  for (const std::string bad : {"monday", "Mon", "", "x"}) {
    ScheduleConfig c;
    c.days = {bad};
    EXPECT_FALSE(Schedule::create(c)) << "accepted day \"" << bad << "\"";
  }
}

// The schedule and the config parser agree on what an opening time is (a
// Config made in code reaches Schedule::create without the parser's check).
TEST(Schedule, AcceptsExactlyTheOpeningTimesTheConfigAccepts) {
  for (const std::string text :
       {"10:00-18:00", "9:30-17:00", "20:00-02:00", "00:00-24:00", "18:00-24:00", "24:00-02:00", "10:00-10:00",
        "10:5-11:00", " 10:00-18:00", "10:00- 18:00", "+10:00-18:00"}) {
    ScheduleConfig c;
    c.open = {text};
    const bool schedule_accepts = static_cast<bool>(Schedule::create(c));
    const bool config_accepts = static_cast<bool>(parse_config("[schedule]\nopen = [\"" + text + "\"]\n", "t.toml"));
    EXPECT_EQ(schedule_accepts, config_accepts)
        << "\"" << text << "\": Schedule::create " << (schedule_accepts ? "accepts" : "rejects") << ", parse_config "
        << (config_accepts ? "accepts" : "rejects");
  }
}

// ---- Piece: closed hours -----------------------------------------------------------

constexpr int kW = 32;
constexpr int kH = 24;

Frame filled(std::uint8_t value) {
  Frame f;
  f.allocate({kW, kH, ColourModel::Rgb});
  fill(f, value, static_cast<std::uint8_t>(value / 2), static_cast<std::uint8_t>(255 - value));
  return f;
}

std::unique_ptr<Piece> piece_of(const std::string& toml) {
  auto config = parse_config(toml, "piece.toml");
  EXPECT_TRUE(config) << config.error().message;
  if (!config) return nullptr;
  static SoftwareRenderer renderer;  // outlives every piece of this test binary
  auto piece = Piece::create(*config, {kW, kH, ColourModel::Rgb}, renderer);
  EXPECT_TRUE(piece) << piece.error().message;
  return piece ? std::move(piece.value()) : nullptr;
}

bool all_value(const Frame& f, std::uint8_t value) {
  return std::all_of(f.planes[0].pixels.begin(), f.planes[0].pixels.end(), [&](std::uint8_t p) { return p == value; });
}

TEST(Piece, ClosedWithIdleBlackRendersAnAllBlackFrame) {
  auto piece = piece_of(R"(
[buffer]
frames = 8
[[scene]]
name = "show"
[schedule]
open = ["10:00-11:00"]
idle = "black"
)");
  ASSERT_TRUE(piece);
  (void)piece->ingest(filled(200));
  Frame out;
  out.allocate({kW, kH, ColourModel::Rgb});
  const PresenceSnapshot nobody;

  FrameReport r = piece->render(0.0, 1.0 / 30, at(2, 10, 30), nobody, out);
  EXPECT_TRUE(r.open);
  ASSERT_NE(r.scene, nullptr);
  EXPECT_EQ(*r.scene, "show");
  EXPECT_EQ(out.planes[0].pixels, filled(200).planes[0].pixels);

  for (const LocalTime& closed : {at(2, 9, 59, 59), at(2, 11), at(2, 23), at(3, 3)}) {
    fill(out, 7, 7, 7);
    r = piece->render(1.0, 1.0 / 30, closed, nobody, out);
    EXPECT_FALSE(r.open);
    ASSERT_NE(r.scene, nullptr);
    EXPECT_EQ(*r.scene, "black");
    EXPECT_EQ(r.next, nullptr);
    EXPECT_TRUE(all_value(out, 0)) << "not black at " << closed.seconds;
  }
  // Open again: the scene shows again.
  r = piece->render(2.0, 1.0 / 30, at(3, 10, 0, 1), nobody, out);
  EXPECT_TRUE(r.open);
  EXPECT_EQ(out.planes[0].pixels, filled(200).planes[0].pixels);
}

TEST(Piece, ClosedWithAnIdleSceneRendersThatScene) {
  // "old" shows the frame 5 frames ago; "show" the newest.
  auto piece = piece_of(R"(
[buffer]
frames = 16
prefill = false
[[scene]]
name = "show"
[[scene]]
name = "old"
effect = "planes"
[scene.planes]
front = { age = 5 }
[schedule]
open = ["10:00-11:00"]
idle = "old"
)");
  ASSERT_TRUE(piece);
  for (int k = 0; k < 10; ++k) (void)piece->ingest(filled(static_cast<std::uint8_t>(100 + k)));
  Frame out;
  out.allocate({kW, kH, ColourModel::Rgb});
  const PresenceSnapshot nobody;

  FrameReport r = piece->render(0.0, 1.0 / 30, at(0, 10, 15), nobody, out);
  EXPECT_TRUE(r.open);
  EXPECT_EQ(*r.scene, "show");
  EXPECT_EQ(out.planes[0].pixels, filled(109).planes[0].pixels);

  r = piece->render(0.1, 1.0 / 30, at(0, 12), nobody, out);
  EXPECT_FALSE(r.open);
  ASSERT_NE(r.scene, nullptr);
  EXPECT_EQ(*r.scene, "old");
  EXPECT_EQ(out.planes[0].pixels, filled(104).planes[0].pixels);
}

TEST(Piece, TheIdleSceneStartsOverAtEachClosure) {
  // "old"'s age follows its scene time: 0 frames at 0 s, 8 frames at 1 s.
  auto piece = piece_of(R"(
[buffer]
frames = 16
prefill = false
[[scene]]
name = "show"
[[scene]]
name = "old"
effect = "planes"
[[scene.animate]]
param = "front.age"
keys = [[0, 0], [1, 8]]
ease = "linear"
[schedule]
open = ["10:00-11:00"]
idle = "old"
)");
  ASSERT_TRUE(piece);
  for (int k = 0; k < 16; ++k) (void)piece->ingest(filled(static_cast<std::uint8_t>(100 + k)));
  Frame out;
  out.allocate({kW, kH, ColourModel::Rgb});
  const PresenceSnapshot nobody;
  (void)piece->render(99.0, 1.0 / 30, at(0, 10, 59), nobody, out);  // open
  (void)piece->render(100.0, 1.0 / 30, at(0, 11), nobody, out);     // closes: the idle scene at 0 s
  EXPECT_EQ(out.planes[0].pixels, filled(115).planes[0].pixels);
  (void)piece->render(100.5, 1.0 / 30, at(0, 11, 0, 1), nobody, out);  // 0.5 s into the closure: age 4
  EXPECT_EQ(out.planes[0].pixels, filled(111).planes[0].pixels);
  (void)piece->render(130.0, 1.0 / 30, at(1, 10, 30), nobody, out);  // open the next day: "show"
  EXPECT_EQ(out.planes[0].pixels, filled(115).planes[0].pixels);
  (void)piece->render(200.0, 1.0 / 30, at(1, 11), nobody, out);  // closes again: starts over
  EXPECT_EQ(out.planes[0].pixels, filled(115).planes[0].pixels);
  (void)piece->render(200.5, 1.0 / 30, at(1, 11, 0, 1), nobody, out);
  EXPECT_EQ(out.planes[0].pixels, filled(111).planes[0].pixels);
}

}  // namespace
}  // namespace stfx
