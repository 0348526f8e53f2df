// The pre-warm of the render's team (control/team_warmer.h, render.prewarm):
// the wait runs on the caller's thread, inside a region only where it should
// (more than one thread, an arrival expected, the real clock), exceptions
// come out, a stalled wait leaves no thread spinning; and through the run
// loop: the frames, the output and the stats are the same with it as
// without, a stop during a long wait ends the run, the virtual clock and one
// thread never start a team. No timing is asserted: waits for a state are
// bounded only so that a broken build fails instead of hanging.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "control/config.h"
#include "control/run_loop.h"
#include "control/team_warmer.h"
#include "live/clock.h"
#include "run_support.h"
#include "sources.h"

namespace stfx {
namespace {

using namespace std::chrono_literals;

// Polls `state` until it holds; false after `cap` (a generous bound, not a
// timing requirement: only a broken warmer gets there).
bool eventually(const std::function<bool()>& state, std::chrono::seconds cap = std::chrono::seconds(30)) {
  const auto until = std::chrono::steady_clock::now() + cap;
  while (!state()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

// ---- the warmer alone --------------------------------------------------------------

TEST(TeamWarmer, OneThreadOrNoLeadRunsTheWaitPlainly) {
  for (const auto& [threads, lead] : {std::pair{1, 0.002}, std::pair{2, 0.0}}) {
    WarmCounters counters;
    TeamWarmer warmer(lead, 1.0 / 60.0, counters);
    const auto caller = std::this_thread::get_id();
    for (int k = 0; k < 4; ++k) {
      const int level = warmer.run(threads, [&] {
        EXPECT_EQ(std::this_thread::get_id(), caller);
        return omp_get_level();
      });
      EXPECT_EQ(level, 0) << threads << " threads, lead " << lead;
    }
    EXPECT_EQ(counters.waits.load(), 0);
  }
}

TEST(TeamWarmer, TheWaitRunsOnTheCallersThreadInsideARegionFromTheSecondOn) {
  WarmCounters counters;
  TeamWarmer warmer(0.002, 1.0 / 60.0, counters);
  const auto caller = std::this_thread::get_id();
  std::vector<int> levels;
  std::vector<int> teams;
  for (int k = 0; k < 6; ++k) {
    warmer.run(2, [&] {
      EXPECT_EQ(std::this_thread::get_id(), caller);
      levels.push_back(omp_get_level());
      teams.push_back(omp_get_num_threads());
      std::this_thread::sleep_for(16ms);  // a frame's interval
    });
  }
  EXPECT_EQ(levels, (std::vector<int>{0, 1, 1, 1, 1, 1}));  // the first: no arrival expected yet
  EXPECT_EQ(teams, (std::vector<int>{1, 2, 2, 2, 2, 2}));
  EXPECT_EQ(counters.waits.load(), 5);
  EXPECT_EQ(counters.warm.load() + counters.cold.load(), 5);
  EXPECT_EQ(counters.spinning.load(), 0);
}

TEST(TeamWarmer, AnExceptionInTheWaitComesOutAndTheNextWaitWorks) {
  WarmCounters counters;
  TeamWarmer warmer(0.002, 1.0 / 60.0, counters);
  warmer.run(2, [] {});
  EXPECT_THROW(warmer.run(2, [] { throw std::runtime_error("camera"); }), std::runtime_error);
  EXPECT_EQ(warmer.run(2, [] { return 7; }), 7);
  EXPECT_EQ(counters.waits.load(), 2);
  EXPECT_EQ(counters.spinning.load(), 0);
}

// A frame that does not come: the threads spin in the expected window and
// its kRearms successors, then block; none is left spinning while the wait
// goes on.
TEST(TeamWarmer, AStalledWaitLeavesNoThreadSpinning) {
  WarmCounters counters;
  TeamWarmer warmer(0.002, 1.0 / 60.0, counters);
  warmer.run(2, [] {});
  bool parked = false;
  warmer.run(
      2, [&] { parked = eventually([&] { return counters.parked.load() == 1 && counters.spinning.load() == 0; }); });
  EXPECT_TRUE(parked) << "expired " << counters.expired.load() << ", spinning " << counters.spinning.load();
  EXPECT_EQ(counters.expired.load(), TeamWarmer::kRearms + 1);
  EXPECT_EQ(counters.cold.load(), 1);
  EXPECT_EQ(counters.spinning.load(), 0);
  // And the next wait keeps the team again.
  warmer.run(2, [] {});
  EXPECT_EQ(counters.waits.load(), 2);
}

// ---- through the run loop -------------------------------------------------------

// A clock the run loop takes for a real one (it paces, it drops late frames)
// that is exactly where the loop last waited until: no frame is ever late, so
// a run is deterministic while the warmer works on the wall clock.
class SteppedClock final : public Clock {
 public:
  [[nodiscard]] double now() const override { return now_; }
  void wait_until(double seconds) override { now_ = std::max(now_, seconds); }
  void advance_to(double /*seconds*/) override {}
  [[nodiscard]] bool is_virtual() const override { return false; }

 private:
  double now_ = 0.0;
};

// Frames of `spec`, each released one interval after the previous like a
// camera's; optionally blocking before frame `stall_at` until `resume()`
// holds, and with frame `gap_at` stamped an hour later.
class CameraLike final : public FrameSource {
 public:
  explicit CameraLike(const std::string& spec) {
    auto inner = open_source(spec);
    EXPECT_TRUE(inner) << inner.error().message;
    if (inner) inner_ = std::move(inner.value());
  }
  [[nodiscard]] const SourceInfo& info() const override { return inner_->info(); }
  Result<bool> next(Frame& frame, double& timestamp) override {
    const auto interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / info().fps));
    if (delivered_ == 0) release_ = std::chrono::steady_clock::now();
    release_ += interval;
    std::this_thread::sleep_until(release_);
    if (delivered_ == stall_at) {
      stall_seen = eventually(resume);
      release_ = std::chrono::steady_clock::now();
    }
    auto more = inner_->next(frame, timestamp);
    if (delivered_ >= gap_at) timestamp += 3600.0;
    delivered.store(++delivered_);
    return more;
  }
  int stall_at = -1;
  int gap_at = 1 << 30;
  std::function<bool()> resume;
  bool stall_seen = false;
  std::atomic<int> delivered{0};

 private:
  std::unique_ptr<FrameSource> inner_;
  std::chrono::steady_clock::time_point release_;
  int delivered_ = 0;
};

Config piece(const char* toml, int threads, double prewarm) {
  auto config = parse_config(toml, "piece.toml");
  EXPECT_TRUE(config) << config.error().message;
  Config c = config ? *config : Config{};
  c.render.threads = threads;
  c.render.prewarm = prewarm;
  return c;
}

RunOptions frames(std::int64_t n, WarmCounters& counters) {
  RunOptions o = test::software_run();
  o.max_frames = n;
  o.quiet = true;
  o.watch_config = false;
  o.warm = &counters;
  return o;
}

const char* const kTimeMap = R"(
[buffer]
frames = 24
[[scene]]
name = "ramp"
effect = "time-map"
[scene.time_map]
generator = "radial"
shutter = 2
)";

const char* const kLiquid = R"(
[buffer]
frames = 30
[[scene]]
name = "pond"
effect = "liquid-time"
[scene.liquid]
depth = 25
field_divisor = 4
)";

const std::string kCamera = "virtual:shapes?size=64x48&fps=60";

struct Outcome {
  RunStats stats;
  std::vector<std::uint64_t> hashes;
};

Outcome run(const Config& config, Clock& clock, WarmCounters& counters, std::int64_t n = 40) {
  CameraLike source(kCamera);
  test::HashSink sink;
  auto stats = run_piece(config, source, sink, clock, test::no_presence, frames(n, counters));
  EXPECT_TRUE(stats) << stats.error().message;
  return {stats ? *stats : RunStats{}, sink.hashes};
}

TEST(RunLoopWarm, FramesOutputAndStatsAreTheSameWithThePrewarmAsWithout) {
  for (const char* toml : {kTimeMap, kLiquid}) {
    WarmCounters off_counters;
    WarmCounters on_counters;
    SteppedClock off_clock;
    SteppedClock on_clock;
    const Outcome off = run(piece(toml, 2, 0.0), off_clock, off_counters);
    const Outcome on = run(piece(toml, 2, 0.002), on_clock, on_counters);
    ASSERT_EQ(off.hashes.size(), 40U);
    EXPECT_EQ(on.hashes, off.hashes);
    EXPECT_NE(off.hashes.front(), off.hashes.back());  // the pictures move
    EXPECT_EQ(on.stats.frames_in, off.stats.frames_in);
    EXPECT_EQ(on.stats.frames_out, off.stats.frames_out);
    EXPECT_EQ(on.stats.dropped, off.stats.dropped);
    EXPECT_EQ(on.stats.seconds, off.stats.seconds);
    // Every wait but the first (no arrival known yet) in a region; off: none.
    EXPECT_EQ(on_counters.waits.load(), on.stats.frames_in - 1);
    EXPECT_EQ(on_counters.warm.load() + on_counters.cold.load(), on_counters.waits.load());
    EXPECT_EQ(on_counters.spinning.load(), 0);
    EXPECT_EQ(off_counters.waits.load(), 0);
  }
}

TEST(RunLoopWarm, TheVirtualClockAndOneThreadStartNoTeam) {
  WarmCounters virtual_counters;
  VirtualClock virtual_clock;
  const Outcome a = run(piece(kTimeMap, 2, 0.002), virtual_clock, virtual_counters, 10);
  EXPECT_EQ(a.hashes.size(), 10U);
  EXPECT_EQ(virtual_counters.waits.load(), 0);
  WarmCounters one_counters;
  SteppedClock stepped;
  const Outcome b = run(piece(kTimeMap, 1, 0.002), stepped, one_counters, 10);
  EXPECT_EQ(b.hashes, a.hashes);
  EXPECT_EQ(one_counters.waits.load(), 0);
}

TEST(RunLoopWarm, ACameraThatStopsDeliveringLeavesNoThreadSpinning) {
  WarmCounters counters;
  CameraLike source(kCamera);
  source.stall_at = 5;
  source.resume = [&counters] { return counters.parked.load() >= 1 && counters.spinning.load() == 0; };
  test::HashSink sink;
  SteppedClock clock;
  auto stats = run_piece(piece(kLiquid, 2, 0.002), source, sink, clock, test::no_presence, frames(8, counters));
  ASSERT_TRUE(stats) << stats.error().message;
  EXPECT_TRUE(source.stall_seen) << "parked " << counters.parked.load() << ", spinning " << counters.spinning.load();
  EXPECT_EQ(stats->frames_out, 8);
  EXPECT_GE(counters.expired.load(), TeamWarmer::kRearms + 1);
  EXPECT_EQ(counters.spinning.load(), 0);
}

TEST(RunLoopWarm, AStopDuringALongWaitEndsTheRun) {
  WarmCounters counters;
  CameraLike source("virtual:shapes?size=64x48&fps=10");  // a late frame is unlikely to be dropped
  source.gap_at = 3;                                      // due an hour later: the real clock waits for it
  test::HashSink sink;
  SteadyClock clock;
  std::atomic<bool> stop{false};
  RunOptions options = frames(-1, counters);
  options.stop = &stop;
  std::thread stopper([&] {
    (void)eventually([&] { return source.delivered.load() >= 4; });
    stop.store(true);
  });
  auto stats = run_piece(piece(kTimeMap, 2, 0.002), source, sink, clock, test::no_presence, options);
  stopper.join();
  ASSERT_TRUE(stats) << stats.error().message;
  EXPECT_EQ(stats->frames_in, 4);
  EXPECT_EQ(stats->frames_out + stats->dropped, 3);
  EXPECT_EQ(counters.spinning.load(), 0);
}

}  // namespace
}  // namespace stfx
