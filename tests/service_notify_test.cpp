// The service side of the run loop (control/service_notifier.h) and of
// `stfx run` under systemd's notify protocol:
//  - in process, with a recording notifier: READY exactly once and only
//    after the first frame reached the sink; WATCHDOG only right after
//    presented frames (none while every frame is dropped, none while the
//    source hangs); RELOADING then READY around a forced (SIGHUP) reload,
//    which applies even though the file did not change; STOPPING once, also
//    when the run fails; the STATUS line with fps and scene;
//  - end to end, `stfx run` with $NOTIFY_SOCKET on a datagram socket of the
//    test and $WATCHDOG_USEC set: READY=1 once, WATCHDOG=1 again and again
//    while frames flow, STATUS= with fps and scene, RELOADING=1 and READY=1
//    on SIGHUP, STOPPING=1 and exit 0 on SIGTERM.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "control/config.h"
#include "control/run_loop.h"
#include "control/service_notifier.h"
#include "control/status_board.h"
#include "live/clock.h"
#include "run_support.h"
#include "service_support.h"
#include "sources.h"
#include "test_support.h"

namespace stfx {
namespace {

const char* const kPiece = R"(
[source]
spec = "virtual:shapes?size=64x48&fps=30"
[buffer]
frames = 8
[[scene]]
name = "ramp"
effect = "time-map"
duration = 60
[scene.time_map]
generator = "radial"
)";

// Every call, in order, into one shared event list (the sink writes to it too).
class RecordingNotifier final : public ServiceNotifier {
 public:
  RecordingNotifier(std::vector<std::string>& events, double interval) : events_(events), interval_(interval) {}
  void ready() override { events_.emplace_back("ready"); }
  void watchdog() override { events_.emplace_back("watchdog"); }
  void status(std::string_view text) override { events_.push_back("status " + std::string(text)); }
  void reloading() override { events_.emplace_back("reloading"); }
  void stopping() override { events_.emplace_back("stopping"); }
  [[nodiscard]] double watchdog_interval() const override { return interval_; }

 private:
  std::vector<std::string>& events_;
  double interval_;
};

class RecordingSink final : public FrameSink {
 public:
  explicit RecordingSink(std::vector<std::string>& events, int fail_at = -1) : events_(events), fail_at_(fail_at) {}
  Result<void> write(const Frame& /*frame*/) override {
    if (writes_++ == fail_at_) return internal_error("sink: disk full");
    events_.emplace_back("write");
    return {};
  }
  Result<void> finish() override {
    events_.emplace_back("finish");
    return {};
  }

 private:
  std::vector<std::string>& events_;
  int fail_at_;
  int writes_ = 0;
};

// Frames of an inner source, each after `delay` of wall time, timestamps at
// the inner source's rate; from frame `hang_at` on, next() blocks until
// `release` is set (a camera that stopped delivering).
class SlowSource final : public FrameSource {
 public:
  SlowSource(std::unique_ptr<FrameSource> inner, std::chrono::milliseconds delay, int hang_at = -1,
             const std::atomic<bool>* release = nullptr)
      : inner_(std::move(inner)), delay_(delay), hang_at_(hang_at), release_(release) {}
  [[nodiscard]] const SourceInfo& info() const override { return inner_->info(); }
  Result<bool> next(Frame& frame, double& timestamp) override {
    if (count_++ == hang_at_) {
      while (!release_->load()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      return false;
    }
    std::this_thread::sleep_for(delay_);
    return inner_->next(frame, timestamp);
  }

 private:
  std::unique_ptr<FrameSource> inner_;
  std::chrono::milliseconds delay_;
  int hang_at_;
  const std::atomic<bool>* release_;
  int count_ = 0;
};

Result<std::unique_ptr<PresenceProvider>> no_presence(const Config& /*config*/) {
  return std::unique_ptr<PresenceProvider>(std::make_unique<NoPresence>());
}

class ServiceLoop : public testing::Test {
 protected:
  void SetUp() override {
    path_ = dir_.file("piece.toml");
    test::write_file(path_, kPiece);
    auto config = load_config(path_);
    ASSERT_TRUE(config) << config.error().message;
    config_ = *config;
  }
  static std::unique_ptr<FrameSource> shapes() {
    auto source = open_source("virtual:shapes?size=64x48&fps=30");
    EXPECT_TRUE(source) << source.error().message;
    return source ? std::move(source.value()) : nullptr;
  }
  static long count(const std::vector<std::string>& events, const std::string& what) {
    return std::count(events.begin(), events.end(), what);
  }
  test::ScratchDir dir_;
  std::string path_;
  Config config_;
};

TEST_F(ServiceLoop, ReadyOnceAfterTheFirstFrameAndWatchdogOnlyAfterShownFrames) {
  std::vector<std::string> events;
  RecordingNotifier notifier(events, 1e-9);  // a ping after every shown frame
  RecordingSink sink(events);
  auto source = shapes();
  VirtualClock clock;
  RunOptions options = test::software_run();
  options.max_frames = 20;
  options.quiet = true;
  options.notifier = &notifier;
  auto stats = run_piece(config_, *source, sink, clock, no_presence, options);
  ASSERT_TRUE(stats) << stats.error().message;

  ASSERT_GE(events.size(), 3U);
  EXPECT_EQ(events[0], "write") << "nothing before the first frame is shown";
  EXPECT_EQ(events[1], "ready");
  EXPECT_EQ(count(events, "ready"), 1);
  EXPECT_EQ(count(events, "write"), 20);
  EXPECT_EQ(count(events, "watchdog"), 20);
  // Each ping right after a write.
  for (std::size_t k = 0; k < events.size(); ++k) {
    if (events[k] != "watchdog") continue;
    ASSERT_GE(k, 1U);
    EXPECT_TRUE(events[k - 1] == "write" || events[k - 1] == "ready") << k;
  }
  EXPECT_EQ(count(events, "stopping"), 1);
  // STOPPING before the sink finishes (systemd hears it while we flush).
  EXPECT_LT(std::find(events.begin(), events.end(), "stopping"), std::find(events.begin(), events.end(), "finish"));
}

TEST_F(ServiceLoop, PingsAreSpacedByTheInterval) {
  std::vector<std::string> events;
  RecordingNotifier notifier(events, 0.05);
  RecordingSink sink(events);
  auto source = shapes();
  VirtualClock clock;
  RunOptions options = test::software_run();
  options.max_frames = 30;
  options.quiet = true;
  options.notifier = &notifier;
  options.after_frame = [](std::int64_t) { std::this_thread::sleep_for(std::chrono::milliseconds(10)); };
  const auto start = test::Steady::now();
  ASSERT_TRUE(run_piece(config_, *source, sink, clock, no_presence, options));
  const double took = test::seconds_since(start);
  // 30 frames over >= 300 ms: a ping at the first frame, then one every >= 50 ms.
  const long pings = count(events, "watchdog");
  EXPECT_GE(pings, 3);
  EXPECT_LE(pings, 1 + static_cast<long>(took / 0.05)) << took << " s";
  EXPECT_LT(pings, 30);
}

TEST_F(ServiceLoop, NoPingsWhileEveryFrameIsDropped) {
  std::vector<std::string> events;
  RecordingNotifier notifier(events, 1e-9);
  RecordingSink sink(events);
  // 30 fps timestamps, but a frame only every 100 ms: after the first, each
  // is more than a frame late on the real clock and dropped.
  SlowSource source(shapes(), std::chrono::milliseconds(100));
  SteadyClock clock;
  RunOptions options = test::software_run();
  options.max_seconds = 12.0 / 30.0;
  options.quiet = true;
  options.notifier = &notifier;
  auto stats = run_piece(config_, source, sink, clock, no_presence, options);
  ASSERT_TRUE(stats) << stats.error().message;
  EXPECT_GE(stats->dropped, 8);
  EXPECT_EQ(stats->frames_out, count(events, "write"));
  EXPECT_EQ(count(events, "watchdog"), stats->frames_out);
  EXPECT_LE(stats->frames_out, 3);
}

TEST_F(ServiceLoop, PingsStopWhileTheSourceHangs) {
  std::vector<std::string> events;
  RecordingNotifier notifier(events, 1e-9);
  RecordingSink sink(events);
  std::atomic<bool> release{false};
  SlowSource source(shapes(), std::chrono::milliseconds(0), 10, &release);
  VirtualClock clock;
  RunOptions options = test::software_run();
  options.quiet = true;
  options.notifier = &notifier;
  std::thread run([&] { ASSERT_TRUE(run_piece(config_, source, sink, clock, no_presence, options)); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // Hung for 300 ms: exactly the 10 pings of the 10 frames, none since.
  const std::vector<std::string> during = events;
  release.store(true);
  run.join();
  EXPECT_EQ(count(during, "write"), 10);
  EXPECT_EQ(count(during, "watchdog"), 10);
  EXPECT_EQ(during.back(), "watchdog");
}

TEST_F(ServiceLoop, AForcedReloadAppliesAnUnchangedFileBetweenReloadingAndReady) {
  std::vector<std::string> events;
  RecordingNotifier notifier(events, 0.0);  // no watchdog
  RecordingSink sink(events);
  auto source = shapes();
  VirtualClock clock;
  std::atomic<bool> reload{false};
  RunOptions options = test::software_run();
  options.max_frames = 10;
  options.quiet = true;
  options.notifier = &notifier;
  options.reload = &reload;
  options.after_frame = [&reload](std::int64_t index) {
    if (index == 4) reload.store(true);  // SIGHUP
  };
  auto stats = run_piece(config_, *source, sink, clock, no_presence, options);
  ASSERT_TRUE(stats) << stats.error().message;
  EXPECT_EQ(stats->reloads, 1);
  EXPECT_FALSE(reload.load()) << "the loop takes the request";
  EXPECT_EQ(count(events, "watchdog"), 0);
  const auto reloading = std::find(events.begin(), events.end(), "reloading");
  ASSERT_NE(reloading, events.end());
  EXPECT_EQ(std::count(events.begin(), reloading, "write"), 5);
  ASSERT_NE(reloading + 1, events.end());
  EXPECT_EQ(*(reloading + 1), "ready") << "the reload ends with READY";
  EXPECT_EQ(count(events, "ready"), 2);
}

TEST_F(ServiceLoop, AForcedReloadOfABrokenFileKeepsThePieceAndStillEndsWithReady) {
  std::vector<std::string> events;
  RecordingNotifier notifier(events, 0.0);
  RecordingSink sink(events);
  auto source = shapes();
  VirtualClock clock;
  std::atomic<bool> reload{false};
  RunOptions options = test::software_run();
  options.max_frames = 10;
  options.quiet = true;
  options.watch_config = false;  // only SIGHUP reloads
  options.notifier = &notifier;
  options.reload = &reload;
  options.after_frame = [&](std::int64_t index) {
    if (index == 2) test::write_file(path_, "[buffer]\nframes = \"many\"\n");  // not seen: watching is off
    if (index == 4) reload.store(true);
  };
  auto stats = run_piece(config_, *source, sink, clock, no_presence, options);
  ASSERT_TRUE(stats) << stats.error().message;
  EXPECT_EQ(stats->reloads, 0);
  EXPECT_EQ(stats->rejected_reloads, 1);
  EXPECT_EQ(stats->frames_out, 10);
  const auto reloading = std::find(events.begin(), events.end(), "reloading");
  ASSERT_NE(reloading, events.end());
  EXPECT_EQ(*(reloading + 1), "ready");
}

TEST_F(ServiceLoop, StoppingIsToldOnceAlsoWhenTheRunFails) {
  std::vector<std::string> events;
  RecordingNotifier notifier(events, 0.0);
  RecordingSink sink(events, /*fail_at=*/3);
  auto source = shapes();
  VirtualClock clock;
  RunOptions options = test::software_run();
  options.max_frames = 10;
  options.quiet = true;
  options.notifier = &notifier;
  auto stats = run_piece(config_, *source, sink, clock, no_presence, options);
  ASSERT_FALSE(stats);
  EXPECT_EQ(stats.error().message, "sink: disk full");
  EXPECT_EQ(count(events, "stopping"), 1);
  EXPECT_EQ(events.back(), "stopping");
}

TEST_F(ServiceLoop, StatusLineWithFpsAndSceneOnceASecondAlsoWhenQuiet) {
  std::vector<std::string> events;
  RecordingNotifier notifier(events, 0.0);
  RecordingSink sink(events);
  auto source = shapes();
  VirtualClock clock;
  StatusBoard board;
  RunOptions options = test::software_run();
  options.max_frames = 60;
  options.quiet = true;  // no line on stderr, but systemd and the board still hear it
  options.notifier = &notifier;
  options.board = &board;
  options.after_frame = [](std::int64_t) { std::this_thread::sleep_for(std::chrono::milliseconds(20)); };
  ASSERT_TRUE(run_piece(config_, *source, sink, clock, no_presence, options));
  std::vector<std::string> lines;
  for (const std::string& e : events)
    if (e.rfind("status ", 0) == 0) lines.push_back(e);
  ASSERT_GE(lines.size(), 1U);
  EXPECT_NE(lines[0].find(" fps"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("scene ramp"), std::string::npos) << lines[0];
  const StatusSnapshot s = board.read();
  EXPECT_EQ(s.state, "stopping");
  EXPECT_EQ(s.scene, "ramp");
  EXPECT_EQ(s.frames_out, 60);
  EXPECT_EQ(s.frames_in, 60);
  EXPECT_GT(s.fps, 10.0);
  EXPECT_LT(s.fps, 60.0);
  EXPECT_EQ(s.source, "virtual:shapes 64x48 at 30 fps");
  EXPECT_EQ(s.config, path_);
  EXPECT_EQ(s.buffer_capacity, 8);
}

// ---- end to end: stfx run under a stand-in for systemd --------------------------

std::vector<std::string> texts(const std::vector<test::NotifySocket::Message>& messages) {
  std::vector<std::string> out;
  for (const auto& m : messages) out.push_back(m.text);
  return out;
}

TEST(ServiceNotify, StfxRunSpeaksTheNotifyProtocol) {
  test::ScratchDir dir;
  const std::string config = dir.file("piece.toml");
  test::write_file(config, kPiece);
  test::NotifySocket socket(dir.file("notify"));
  ASSERT_TRUE(socket.bound());
  const auto start = test::Steady::now();
  test::Child child({STFX_CLI, "run", config, "-q"}, {"NOTIFY_SOCKET=" + dir.file("notify"), "WATCHDOG_USEC=400000"});
  // Until a status line came and the pings have run for a while (the start
  // itself may take seconds on a loaded machine).
  std::vector<test::NotifySocket::Message> got;
  std::vector<std::string> all;
  auto has_status = [&all] {
    return std::any_of(all.begin(), all.end(), [](const std::string& t) { return t.rfind("STATUS=", 0) == 0; });
  };
  while (test::seconds_since(start) < 30.0 &&
         !(has_status() && std::count(all.begin(), all.end(), "WATCHDOG=1") >= 15)) {
    socket.collect(100, start, got);
    all = texts(got);
  }
  auto first = [&all](const std::string& text) {
    return static_cast<long>(std::find(all.begin(), all.end(), text) - all.begin());
  };
  ASSERT_EQ(std::count(all.begin(), all.end(), "READY=1"), 1) << child.output();
  EXPECT_LT(first("READY=1"), first("WATCHDOG=1")) << "no ping before the first frame";
  // WATCHDOG_USEC = 0.4 s: a ping every 0.1 s while frames flow.
  std::vector<double> ping_times;
  for (const auto& m : got)
    if (m.text == "WATCHDOG=1") ping_times.push_back(m.at);
  ASSERT_GE(ping_times.size(), 15U) << child.output();
  // Not one per frame (30 a second): about 10 a second since READY (times
  // are when the test read them, so with some slack).
  double ready_at = 0.0;
  for (const auto& m : got)
    if (m.text == "READY=1") ready_at = m.at;
  EXPECT_LE(static_cast<double>(ping_times.size()), 3.0 + (test::seconds_since(start) - ready_at + 0.5) / 0.1);
  const auto status =
      std::find_if(all.begin(), all.end(), [](const std::string& t) { return t.rfind("STATUS=", 0) == 0; });
  ASSERT_NE(status, all.end());
  EXPECT_NE(status->find(" fps"), std::string::npos) << *status;
  EXPECT_NE(status->find("scene ramp"), std::string::npos) << *status;

  // SIGHUP: RELOADING=1 (with MONOTONIC_USEC), then READY=1.
  child.signal(SIGHUP);
  got.clear();
  socket.collect(1500, start, got);
  all = texts(got);
  const auto reloading =
      std::find_if(all.begin(), all.end(), [](const std::string& t) { return t.rfind("RELOADING=1\n", 0) == 0; });
  ASSERT_NE(reloading, all.end()) << child.output();
  EXPECT_NE(reloading->find("MONOTONIC_USEC="), std::string::npos);
  EXPECT_NE(std::find(reloading, all.end(), "READY=1"), all.end());
  EXPECT_NE(std::find(reloading, all.end(), "WATCHDOG=1"), all.end()) << "frames flow on";

  // SIGTERM: STOPPING=1 and a clean exit well within 2 s.
  const auto term = test::Steady::now();
  child.signal(SIGTERM);
  const int code = child.wait_exit(2.0);
  EXPECT_EQ(code, 0) << child.output();
  EXPECT_LT(test::seconds_since(term), 2.0);
  got.clear();
  socket.collect(100, start, got);
  all = texts(got);
  EXPECT_NE(std::find(all.begin(), all.end(), "STOPPING=1"), all.end());
}

TEST(ServiceNotify, WithoutNotifySocketNothingChanges) {
  test::ScratchDir dir;
  const std::string config = dir.file("piece.toml");
  test::write_file(config, kPiece);
  test::Child child({STFX_CLI, "run", config, "--virtual-clock", "--frames", "20", "-q"}, {"NOTIFY_SOCKET="});
  EXPECT_EQ(child.wait_exit(20.0), 0) << child.output();
  EXPECT_EQ(child.output(), "");
}

}  // namespace
}  // namespace stfx
