// The run loop (runtime/control/run_loop.h) on virtual sources with the
// virtual clock: bit-identical replays (also across thread counts) for a time
// map, Liquid Time with a scripted visitor and planes; hot reload at a frame
// boundary (a valid edit applied from the next frame on, the rolling buffer
// kept; a broken edit rejected with the old piece kept; broken then fixed);
// stopping at max_frames, max_seconds, the source's end and the stop flag; the
// status file; and a fallback source keeping frames flowing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "control/config.h"
#include "control/run_loop.h"
#include "live/clock.h"
#include "presence/scripted_presence.h"
#include "run_support.h"
#include "sources.h"
#include "test_support.h"

namespace stfx {
namespace {

namespace fs = std::filesystem;

const std::string kShapes = "virtual:shapes?size=64x48&fps=30";

class HashSink final : public FrameSink {
 public:
  Result<void> write(const Frame& frame) override {
    hashes.push_back(frame_hash(frame));
    return {};
  }
  Result<void> finish() override {
    ++finished;
    return {};
  }
  std::vector<std::uint64_t> hashes;
  int finished = 0;
};

Result<std::unique_ptr<PresenceProvider>> presence_for(const Config& config) {
  if (config.presence.mode == PresenceMode::Script) return make_scripted_presence(config.presence.script);
  return std::unique_ptr<PresenceProvider>(std::make_unique<NoPresence>());
}

Config config_of(const std::string& toml, const std::string& name = "piece.toml") {
  auto config = parse_config(toml, name);
  EXPECT_TRUE(config) << config.error().message;
  return config ? *config : Config{};
}

struct Outcome {
  RunStats stats;
  std::vector<std::uint64_t> hashes;
  int finished = 0;
};

Outcome run(const Config& config, const std::string& spec, RunOptions options) {
  Outcome result;
  auto source = open_source(spec);
  EXPECT_TRUE(source) << source.error().message;
  if (!source) return result;
  HashSink sink;
  VirtualClock clock;
  auto stats = run_piece(config, *source.value(), sink, clock, presence_for, options);
  EXPECT_TRUE(stats) << stats.error().message;
  if (stats) result.stats = *stats;
  result.hashes = sink.hashes;
  result.finished = sink.finished;
  return result;
}

RunOptions frames(std::int64_t n) {
  RunOptions o = test::software_run();
  o.max_frames = n;
  o.quiet = true;
  o.watch_config = false;
  return o;
}

// ---- determinism -----------------------------------------------------------------

const char* const kTimeMap = R"(
[buffer]
frames = 24
[[scene]]
name = "ramp"
effect = "time-map"
duration = 0.8
transition = 0.3
[scene.time_map]
generator = "radial"
shutter = 2
[[scene]]
name = "noise"
effect = "time-map"
duration = 0.7
transition = 0.2
[scene.time_map]
generator = "noise"
noise_scale = 0.2
[[scene.animate]]
param = "gain"
keys = [[0, 0.2], [0.7, 1]]
)";

const char* const kLiquid = R"(
[buffer]
frames = 30
[presence]
mode = "script"
[[presence.script]]
keys = [[0.1, 0.1, 0.5], [1.4, 0.9, 0.4]]
[[presence.script]]
keys = [[0.3, 0.5, 0.2], [1.0, 0.5, 0.8]]
weight = 0.6
[[scene]]
name = "pond"
effect = "liquid-time"
[scene.liquid]
depth = 25
radius = 0.3
attack = 0.1
relax = 0.5
diffusion = 0.3
ripple = 0.4
field_divisor = 4
)";

const char* const kPlanes = R"(
[buffer]
frames = 30
[render]
interpolation = "cubic"
[[scene]]
name = "lean"
effect = "planes"
[scene.planes]
mode = "parallel"
front = { age = 12, tilt_x = 16, tilt_y = -6 }
slices = 9
step = 1.5
cycle = "ping-pong"
[[scene.animate]]
param = "front.tilt_x"
keys = [[0, -12], [1, 12]]
repeat = "ping-pong"
)";

const char* const kPassthrough = R"(
[buffer]
frames = 30
)";

void expect_deterministic(const char* toml) {
  Config one = config_of(toml);
  one.render.threads = 1;
  Config two = one;
  two.render.threads = 2;
  const Outcome a = run(one, kShapes, frames(45));
  const Outcome b = run(one, kShapes, frames(45));
  const Outcome c = run(two, kShapes, frames(45));
  ASSERT_EQ(a.hashes.size(), 45U);
  EXPECT_EQ(a.hashes, b.hashes) << "two runs differ";
  EXPECT_EQ(a.hashes, c.hashes) << "1 and 2 threads differ";
  // The effect does something: not the source itself.
  const Outcome plain = run(config_of(kPassthrough), kShapes, frames(45));
  EXPECT_NE(a.hashes, plain.hashes);
  // And the pictures move.
  EXPECT_NE(a.hashes.front(), a.hashes.back());
}

TEST(RunLoop, TimeMapReplaysAreBitIdentical) {
  expect_deterministic(kTimeMap);
}
TEST(RunLoop, LiquidTimeWithAScriptedVisitorReplaysAreBitIdentical) {
  expect_deterministic(kLiquid);
}
TEST(RunLoop, PlanesReplaysAreBitIdentical) {
  expect_deterministic(kPlanes);
}

// ---- hot reload ------------------------------------------------------------------

const char* const kBefore = R"(
[buffer]
frames = 24
[[scene]]
name = "plain"
)";

const char* const kAfter = R"(
[buffer]
frames = 24
[[scene]]
name = "mapped"
effect = "time-map"
[scene.time_map]
generator = "horizontal"
)";

const char* const kBroken = R"(
[buffer]
frames = 24
[[scene]
name = "plain"
)";

// Rewrites the file so that both its size and its mtime change.
void rewrite(const std::string& path, const std::string& text) {
  const auto before = fs::last_write_time(path);
  test::write_file(path, text);
  fs::last_write_time(path, before + std::chrono::seconds(2));
}

struct Edit {
  std::int64_t after_frame;
  const char* text;
};

Outcome run_with_edits(const std::vector<Edit>& edits, std::int64_t n = 40) {
  test::ScratchDir dir;
  const std::string path = dir.file("piece.toml");
  test::write_file(path, kBefore);
  auto config = load_config(path);
  EXPECT_TRUE(config) << config.error().message;
  if (!config) return {};
  RunOptions options = frames(n);
  options.watch_config = true;
  options.after_frame = [&](std::int64_t index) {
    for (const Edit& e : edits) {
      if (e.after_frame == index) rewrite(path, e.text);
    }
  };
  return run(*config, kShapes, options);
}

TEST(RunLoop, AValidEditAppliesFromTheNextFrame) {
  const Outcome plain = run_with_edits({});
  const Outcome edited = run_with_edits({{10, kAfter}});
  ASSERT_EQ(plain.hashes.size(), 40U);
  ASSERT_EQ(edited.hashes.size(), 40U);
  EXPECT_EQ(plain.stats.reloads, 0);
  EXPECT_EQ(edited.stats.reloads, 1);
  EXPECT_EQ(edited.stats.rejected_reloads, 0);
  for (std::size_t k = 0; k <= 10; ++k) EXPECT_EQ(edited.hashes[k], plain.hashes[k]) << "frame " << k;
  for (std::size_t k = 11; k < 40; ++k) EXPECT_NE(edited.hashes[k], plain.hashes[k]) << "frame " << k;
}

// Under the real clock a reload is read and built off the frame thread: a slow
// one (1 s here) never stalls the frames, and it applies once it is done.
TEST(RunLoop, ASlowReloadNeverStallsTheFrames) {
  test::ScratchDir dir;
  const std::string path = dir.file("piece.toml");
  test::write_file(path, kBefore);
  auto config = load_config(path);
  ASSERT_TRUE(config) << config.error().message;
  auto source = open_source("virtual:shapes?size=64x48&fps=50");
  ASSERT_TRUE(source) << source.error().message;
  RunOptions options = frames(125);  // 2.5 s of frames
  options.watch_config = true;
  options.reload_delay = 1.0;
  std::vector<std::chrono::steady_clock::time_point> shown;
  options.after_frame = [&](std::int64_t index) {
    shown.push_back(std::chrono::steady_clock::now());
    if (index == 10) rewrite(path, kAfter);
  };
  HashSink sink;
  SteadyClock clock;
  auto stats = run_piece(*config, *source.value(), sink, clock, presence_for, options);
  ASSERT_TRUE(stats) << stats.error().message;
  EXPECT_EQ(stats->reloads, 1) << "the reload was never applied";
  double longest = 0.0;
  for (std::size_t k = 1; k < shown.size(); ++k) {
    longest = std::max(longest, std::chrono::duration<double>(shown[k] - shown[k - 1]).count());
  }
  EXPECT_LT(longest, 0.5) << "a frame waited for the reload";
}

TEST(RunLoop, ABrokenEditIsRejectedAndTheRunningPieceKept) {
  const Outcome plain = run_with_edits({});
  const Outcome broken = run_with_edits({{10, kBroken}});
  EXPECT_EQ(broken.stats.reloads, 0);
  EXPECT_EQ(broken.stats.rejected_reloads, 1);  // logged once, not once per frame
  EXPECT_EQ(broken.hashes, plain.hashes);
}

TEST(RunLoop, ABrokenEditFollowedByAFixedOneAppliesTheFixedOne) {
  const Outcome plain = run_with_edits({});
  const Outcome direct = run_with_edits({{10, kAfter}});
  const Outcome fixed = run_with_edits({{10, kBroken}, {20, kAfter}});
  ASSERT_EQ(fixed.hashes.size(), 40U);
  EXPECT_EQ(fixed.stats.rejected_reloads, 1);
  EXPECT_EQ(fixed.stats.reloads, 1);
  for (std::size_t k = 0; k <= 20; ++k) EXPECT_EQ(fixed.hashes[k], plain.hashes[k]) << "frame " << k;
  for (std::size_t k = 21; k < 40; ++k) {
    EXPECT_NE(fixed.hashes[k], plain.hashes[k]) << "frame " << k;
    // The rolling buffer survived the reload (same shape): the time map sees
    // the same past as in the run edited at frame 10.
    EXPECT_EQ(fixed.hashes[k], direct.hashes[k]) << "frame " << k;
  }
}

TEST(RunLoop, AnEmptiedFileIsASaveInProgressAndTheContentThatFollowsApplies) {
  // An editor that truncates, then writes: the empty moment must not replace
  // the piece with the all-defaults one.
  const Outcome plain = run_with_edits({});
  const Outcome direct = run_with_edits({{10, kAfter}});
  const Outcome saved = run_with_edits({{10, ""}, {20, kAfter}});
  EXPECT_EQ(saved.stats.rejected_reloads, 1);
  EXPECT_EQ(saved.stats.reloads, 1);
  for (std::size_t k = 0; k <= 20; ++k) EXPECT_EQ(saved.hashes[k], plain.hashes[k]) << "frame " << k;
  for (std::size_t k = 21; k < 40; ++k) EXPECT_EQ(saved.hashes[k], direct.hashes[k]) << "frame " << k;
}

TEST(RunLoop, AnEditThatParsesButCannotBeBuiltIsRejected) {
  // The map image is only opened when the piece is built.
  const char* const missing_map = R"(
[buffer]
frames = 24
[[scene]]
effect = "time-map"
[scene.time_map]
image = "no-such-map.png"
)";
  const Outcome plain = run_with_edits({});
  const Outcome r = run_with_edits({{10, missing_map}});
  EXPECT_EQ(r.stats.reloads, 0);
  EXPECT_EQ(r.stats.rejected_reloads, 1);
  EXPECT_EQ(r.hashes, plain.hashes);
}

TEST(RunLoop, AnEditChangingTheBufferShapeStartsAFreshBuffer) {
  const char* const bigger = R"(
[buffer]
frames = 48
[[scene]]
name = "plain"
)";
  const Outcome plain = run_with_edits({});
  const Outcome r = run_with_edits({{10, bigger}, {20, kAfter}});
  EXPECT_EQ(r.stats.reloads, 2);
  EXPECT_EQ(r.stats.rejected_reloads, 0);
  ASSERT_EQ(r.hashes.size(), 40U);
  // Passthrough shows the newest frame whatever the buffer.
  for (std::size_t k = 0; k <= 20; ++k) EXPECT_EQ(r.hashes[k], plain.hashes[k]) << "frame " << k;
}

TEST(RunLoop, WithoutWatchingAnEditIsIgnored) {
  test::ScratchDir dir;
  const std::string path = dir.file("piece.toml");
  test::write_file(path, kBefore);
  auto config = load_config(path);
  ASSERT_TRUE(config) << config.error().message;
  RunOptions options = frames(20);
  options.after_frame = [&](std::int64_t index) {
    if (index == 5) rewrite(path, kAfter);
  };
  const Outcome r = run(*config, kShapes, options);
  EXPECT_EQ(r.stats.reloads, 0);
  EXPECT_EQ(r.hashes, run_with_edits({}, 20).hashes);
}

// ---- stopping ----------------------------------------------------------------------

TEST(RunLoop, MaxFramesStopsAtThatFrame) {
  std::vector<std::int64_t> seen;
  RunOptions options = frames(7);
  options.after_frame = [&](std::int64_t index) { seen.push_back(index); };
  const Outcome r = run(config_of(kPassthrough), kShapes, options);
  EXPECT_EQ(r.stats.frames_out, 7);
  EXPECT_EQ(r.stats.frames_in, 7);
  EXPECT_EQ(r.hashes.size(), 7U);
  EXPECT_EQ(seen, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(r.finished, 1);
  EXPECT_DOUBLE_EQ(r.stats.seconds, 6.0 / 30.0);
}

TEST(RunLoop, MaxSecondsStopsAtThatRunTime) {
  RunOptions options = frames(-1);
  options.max_seconds = 1.0;
  Outcome r = run(config_of(kPassthrough), kShapes, options);
  EXPECT_EQ(r.stats.frames_out, 30);  // t = 0 .. 29/30
  EXPECT_EQ(r.hashes.size(), 30U);
  EXPECT_NEAR(r.stats.seconds, 29.0 / 30.0, 1e-9);
  EXPECT_EQ(r.finished, 1);

  options.max_seconds = 0.5;
  r = run(config_of(kPassthrough), kShapes, options);
  EXPECT_EQ(r.stats.frames_out, 15);

  // Both limits: the first reached wins.
  options.max_seconds = 1.0;
  options.max_frames = 10;
  r = run(config_of(kPassthrough), kShapes, options);
  EXPECT_EQ(r.stats.frames_out, 10);
}

TEST(RunLoop, TheSourcesEndStopsTheRunCleanly) {
  const Outcome r = run(config_of(kPassthrough), kShapes + "&frames=12", frames(-1));
  EXPECT_EQ(r.stats.frames_in, 12);
  EXPECT_EQ(r.stats.frames_out, 12);
  EXPECT_EQ(r.stats.dropped, 0);
  EXPECT_EQ(r.hashes.size(), 12U);
  EXPECT_EQ(r.finished, 1);
  // The same frames as the endless source's first 12.
  EXPECT_EQ(r.hashes, run(config_of(kPassthrough), kShapes, frames(12)).hashes);
}

TEST(RunLoop, TheStopFlagFinishesCleanly) {
  std::atomic<bool> stop{false};
  RunOptions options = frames(-1);
  options.stop = &stop;
  options.after_frame = [&](std::int64_t index) {
    if (index == 3) stop.store(true);
  };
  const Outcome r = run(config_of(kPassthrough), kShapes, options);
  EXPECT_EQ(r.stats.frames_out, 4);
  EXPECT_EQ(r.finished, 1);
}

TEST(RunLoop, PrintHashesDoesNotChangeTheFrames) {
  RunOptions options = frames(5);
  options.print_hashes = true;
  testing::internal::CaptureStdout();
  const Outcome r = run(config_of(kPassthrough), kShapes, options);
  const std::string printed = testing::internal::GetCapturedStdout();
  ASSERT_EQ(r.hashes.size(), 5U);
  for (std::size_t k = 0; k < 5; ++k) {
    char line[64];
    std::snprintf(line, sizeof line, "frame %zu %016llx\n", k, static_cast<unsigned long long>(r.hashes[k]));
    EXPECT_NE(printed.find(line), std::string::npos) << line << "not in:\n" << printed;
  }
}

// ---- status file -----------------------------------------------------------------

// 24 frames a twentieth of a wall second apart (1.2 s: the status line is
// paced by the wall clock, the virtual clock never waits), with a status file;
// its text once the run ended, or "" when there is none.
std::string status_file_after_a_run(bool quiet) {
  test::ScratchDir dir;
  const std::string status = dir.file("status.txt");
  Config config = config_of(std::string(kPassthrough) + "[output]\nstatus_file = \"" + status + "\"\n");
  RunOptions options = frames(24);
  options.quiet = quiet;
  options.after_frame = [](std::int64_t) { std::this_thread::sleep_for(std::chrono::milliseconds(50)); };
  const Outcome r = run(config, kShapes, options);
  EXPECT_EQ(r.stats.frames_out, 24);
  EXPECT_FALSE(fs::exists(status + ".tmp"));
  return fs::exists(status) ? test::read_file(status) : "";
}

TEST(RunLoop, TheStatusLineGoesIntoTheStatusFileOnceAWallSecond) {
  const std::string line = status_file_after_a_run(false);
  ASSERT_FALSE(line.empty()) << "no status file after 1.2 s";
  EXPECT_NE(line.find("scene passthrough"), std::string::npos) << line;
  EXPECT_NE(line.find("fps"), std::string::npos) << line;
  EXPECT_NE(line.find("buffer"), std::string::npos) << line;
  EXPECT_EQ(line.back(), '\n');
  EXPECT_EQ(std::count(line.begin(), line.end(), '\n'), 1) << "one line, rewritten:\n" << line;
  // Stamped with the time and the pid; once the run ended, it says so.
  EXPECT_THAT(line, ::testing::MatchesRegex("^20[0-9][0-9]-[0-9][0-9]-[0-9][0-9]T[0-9:]+[-+][0-9]+ pid " +
                                            std::to_string(::getpid()) + " stopped \\| .*\n$"));
}

// -q quiets stderr, not the status file a technician reads.
TEST(RunLoop, QuietStillWritesTheStatusFile) {
  const std::string line = status_file_after_a_run(true);
  ASSERT_FALSE(line.empty()) << "-q stopped the status file";
  EXPECT_THAT(line, ::testing::HasSubstr(" stopped | "));
}

// ---- schedule with the virtual start -------------------------------------------

// Which of the first `n` output frames were all black.
std::vector<bool> black_frames(const std::string& toml, std::int64_t n) {
  const Outcome r = run(config_of(toml), kShapes, frames(n));
  Frame black;
  black.allocate({64, 48, ColourModel::Rgb});
  const std::uint64_t black_hash = frame_hash(black);  // allocate() zero-fills
  std::vector<bool> result;
  for (const std::uint64_t h : r.hashes) result.push_back(h == black_hash);
  return result;
}

std::int64_t first_open(const std::vector<bool>& black) {
  for (std::size_t k = 0; k < black.size(); ++k) {
    if (!black[k]) {
      for (std::size_t j = k; j < black.size(); ++j) EXPECT_FALSE(black[j]) << "closed again at frame " << j;
      return static_cast<std::int64_t>(k);
    }
  }
  return -1;
}

TEST(RunLoop, TheVirtualStartRehearsesTheOpening) {
  // 2026-12-13 is a Sunday; opening at 10:00, two seconds (60 frames) in.
  const std::string piece = std::string(kPassthrough) + "[schedule]\nopen = [\"10:00-18:00\"]\n";
  EXPECT_EQ(first_open(black_frames(piece + "[clock]\nvirtual_start = \"2026-12-13T09:59:58\"\n", 90)), 60);
  // The TOML local date-time form.
  EXPECT_EQ(first_open(black_frames(piece + "[clock]\nvirtual_start = 2026-12-13T09:59:58\n", 90)), 60);
  EXPECT_EQ(
      first_open(black_frames(piece + "days = [\"sun\"]\n[clock]\nvirtual_start = \"2026-12-13T09:59:58\"\n", 90)), 60);
  EXPECT_EQ(
      first_open(black_frames(piece + "days = [\"mon\"]\n[clock]\nvirtual_start = \"2026-12-13T09:59:58\"\n", 90)), -1);
}

TEST(RunLoop, TheWeekdayTurnsAtLocalMidnight) {
  // Sunday 23:59:59, open Mondays from midnight: opens one second (30 frames) in.
  const std::string piece = std::string(kPassthrough) +
                            "[schedule]\nopen = [\"00:00-02:00\"]\ndays = [\"mon\"]\n"
                            "[clock]\nvirtual_start = \"2026-12-13T23:59:59\"\n";
  EXPECT_EQ(first_open(black_frames(piece, 60)), 30);
  // A range wrapping midnight stays open across it on its evening's day.
  const std::string wrapped = std::string(kPassthrough) +
                              "[schedule]\nopen = [\"20:00-02:00\"]\ndays = [\"sun\"]\n"
                              "[clock]\nvirtual_start = \"2026-12-13T23:59:59\"\n";
  EXPECT_EQ(first_open(black_frames(wrapped, 60)), 0);
}

// ---- fallback ----------------------------------------------------------------------

TEST(RunLoop, AFallbackSourceKeepsFramesFlowingPastThePrimarysEnd) {
  auto primary = open_source(kShapes + "&frames=5");
  ASSERT_TRUE(primary) << primary.error().message;
  auto fallback = open_source("virtual:noise?fps=30", {std::make_pair(64, 48)});
  ASSERT_TRUE(fallback) << fallback.error().message;
  std::unique_ptr<FrameSource> source = make_fallback_source(std::move(primary.value()), std::move(fallback.value()));
  HashSink sink;
  VirtualClock clock;
  const Config config = config_of(kPassthrough);
  auto stats = run_piece(config, *source, sink, clock, presence_for, frames(20));
  ASSERT_TRUE(stats) << stats.error().message;
  EXPECT_EQ(stats->frames_in, 20);
  EXPECT_EQ(stats->frames_out, 20);
  ASSERT_EQ(sink.hashes.size(), 20U);
  EXPECT_GT(stats->seconds, 5.0 / 30.0);  // timestamps carried on
  // The first five are the primary's.
  const Outcome shapes = run(config, kShapes, frames(5));
  for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(sink.hashes[k], shapes.hashes[k]);
  // Then the noise: other pictures, still moving.
  const Outcome more_shapes = run(config, kShapes, frames(20));
  int differing = 0;
  for (std::size_t k = 5; k < 20; ++k) differing += sink.hashes[k] != more_shapes.hashes[k] ? 1 : 0;
  EXPECT_EQ(differing, 15);
  EXPECT_NE(sink.hashes[6], sink.hashes[18]);
}

}  // namespace
}  // namespace stfx
