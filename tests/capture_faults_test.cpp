// Surviving camera faults: the faulty: wrapper (spec, drops, delays,
// injected errors, unplug/replug schedules) and the supervisor (stall ->
// fallback within 2 s, gone -> reopen with backoff 1..60 s, back within 10 s
// of the camera returning, each transition logged once), rehearsed with
// 1,000 unplug/replug cycles through the fake V4L2 device layer under the
// real V4L2 code on a virtual clock (no hang, no leak, output always
// flowing), then once in real time, with the CPU an outage costs, and end to
// end through `stfx run`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/base_sink.h>
#include <sys/resource.h>

#include <array>
#include <chrono>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "capture_fake_support.h"
#include "faulty/faulty_source.h"
#include "live_source.h"
#include "sources.h"
#include "supervisor.h"
#include "test_support.h"

namespace stfx {
namespace {

using capture::LiveSource;
using capture::PixelCode;
using capture::ReadStatus;
using capture::Supervisor;
using capture::v4l2::FakeCamera;
using test::FakeRig;
using test::LogCapture;

// Counts log lines containing each needle, storing nothing (so the heap
// check of the long test sees only the code under test).
class CountingSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  explicit CountingSink(std::vector<std::string> needles) : needles_(std::move(needles)), counts_(needles_.size(), 0) {}
  [[nodiscard]] int count(std::size_t k) {
    const std::lock_guard lock(mutex_);
    return counts_[k];
  }
  [[nodiscard]] int lines() {
    const std::lock_guard lock(mutex_);
    return lines_;
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& message) override {
    ++lines_;
    const std::string_view text(message.payload.data(), message.payload.size());
    for (std::size_t k = 0; k < needles_.size(); ++k) {
      if (text.find(needles_[k]) != std::string_view::npos) ++counts_[k];
    }
  }
  void flush_() override {}

 private:
  std::vector<std::string> needles_;
  std::vector<int> counts_;
  int lines_ = 0;
};

class CountingLog {
 public:
  explicit CountingLog(std::vector<std::string> needles)
      : sink_(std::make_shared<CountingSink>(std::move(needles))), previous_(spdlog::default_logger()) {
    auto logger = std::make_shared<spdlog::logger>("count", sink_);
    logger->set_level(spdlog::level::info);
    spdlog::set_default_logger(logger);
  }
  ~CountingLog() { spdlog::set_default_logger(previous_); }
  CountingLog(const CountingLog&) = delete;
  CountingLog& operator=(const CountingLog&) = delete;
  CountingSink& sink() { return *sink_; }

 private:
  std::shared_ptr<CountingSink> sink_;
  std::shared_ptr<spdlog::logger> previous_;
};

Supervisor& supervisor_of(FrameSource& source) {
  auto* supervisor = dynamic_cast<Supervisor*>(&source);
  EXPECT_NE(supervisor, nullptr) << source.info().description;
  return *supervisor;
}

std::unique_ptr<FrameSource> supervised(const std::string& spec, const std::string& fallback, Clock& clock) {
  SourceOpenOptions options;
  options.clock = &clock;
  auto source = open_supervised_source(spec, fallback, options);
  EXPECT_TRUE(source) << spec << ": " << source.error().message;
  return source ? std::move(*source) : nullptr;
}

// Frames taken the way the run loop takes them: next(), then wait on the
// clock until the frame's time.
struct Driver {
  FrameSource& source;
  Clock& clock;
  Frame frame;
  double last = -1;
  double max_gap = 0;    // seconds between consecutive output frames
  double last_call = 0;  // clock time when next() last returned
  std::uint64_t camera = 0;
  std::uint64_t fallback = 0;
  bool failed = false;

  Driver(FrameSource& s, Clock& c) : source(s), clock(c) { frame.allocate(source.info().format); }

  // One frame; false (and `failed`) when next() did not give one.
  bool step() {
    double timestamp = 0;
    auto got = source.next(frame, timestamp);
    if (!got || !*got) {
      ADD_FAILURE() << "next() " << (got ? "ended" : got.error().message);
      failed = true;
      return false;
    }
    if (last >= 0) {
      EXPECT_GT(timestamp, last);
      max_gap = std::max(max_gap, timestamp - last);
    }
    last = timestamp;
    (test::is_camera_frame(frame) ? camera : fallback) += 1;
    clock.wait_until(timestamp);
    last_call = clock.now();
    return true;
  }
  // Steps until `done` holds or `limit` frames passed; whether it held.
  template <class Done>
  bool until(Done done, int limit) {
    for (int k = 0; k < limit; ++k) {
      if (!step()) return false;
      if (done()) return true;
    }
    return false;
  }
};

// ---- the faulty: spec ------------------------------------------------------

TEST(FaultySpec, SplitsItsKeysFromTheInnerSpec) {
  auto spec = parse_source_spec("faulty:v4l2:/dev/video0?size=640x480&unplug-at=300&fps=30&replug-after=5");
  ASSERT_TRUE(spec) << spec.error().message;
  EXPECT_EQ(spec->scheme, "faulty");
  EXPECT_EQ(spec->target, "v4l2:/dev/video0?size=640x480&fps=30");
  ASSERT_EQ(spec->params.size(), 2u);
  auto plan = capture::fault_plan(*spec);
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->unplug_at, 300u);
  EXPECT_DOUBLE_EQ(plan->replug_after, 5.0);
  EXPECT_EQ(plan->cycles, 1u);
  EXPECT_TRUE(is_live_spec("faulty:virtual:shapes?drop=0.5"));
  auto plain = parse_source_spec("faulty:clips/a.mp4?delay-ms=40");
  ASSERT_TRUE(plain) << plain.error().message;
  EXPECT_EQ(plain->target, "clips/a.mp4");
}

TEST(FaultySpec, RefusesBadFaults) {
  for (const auto& [spec, expected] : std::vector<std::pair<std::string, std::string>>{
           {"faulty:", "no source after 'faulty:'"},
           {"faulty:virtual:shapes?drop=2", "drop=2 is outside 0..1"},
           {"faulty:virtual:shapes?replug-after=3", "replug-after= needs unplug-at="},
           {"faulty:virtual:nope?drop=0.1", "the source under faulty: does not parse"},
           {"faulty:faulty:virtual:shapes", "faulty: under faulty:"},
           {"faulty:virtual:shapes?unplug-at=x", "unplug-at=x is not a whole number"},
       }) {
    auto parsed = parse_source_spec(spec);
    ASSERT_FALSE(parsed) << spec;
    EXPECT_EQ(parsed.error().kind, ErrorKind::BadInput);
    EXPECT_NE(parsed.error().message.find(expected), std::string::npos) << parsed.error().message;
  }
}

// ---- the faults ------------------------------------------------------------

std::unique_ptr<FrameSource> faulty(const std::string& spec, Clock& clock) {
  SourceOpenOptions options;
  options.clock = &clock;
  auto source = open_source(spec, options);
  EXPECT_TRUE(source) << source.error().message;
  return source ? std::move(*source) : nullptr;
}

TEST(Faults, AVirtualInnerComesAtItsRateLikeACamera) {
  VirtualClock clock;
  auto source = faulty("faulty:virtual:shapes?size=64x48&fps=20", clock);
  ASSERT_TRUE(source);
  EXPECT_TRUE(source->info().live);
  Frame frame;
  double timestamp = 0;
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(source->next(frame, timestamp));
  EXPECT_NEAR(clock.now(), 4 / 20.0, 1e-9);  // waited for each frame's time
  EXPECT_NEAR(timestamp, 4 / 20.0, 1e-9);
}

TEST(Faults, DropsAreDeterministicAndDropOneIsAStall) {
  VirtualClock clock;
  auto source = faulty("faulty:virtual:shapes?size=64x48&fps=50&drop=0.5&fault-seed=7", clock);
  ASSERT_TRUE(source);
  Frame frame;
  double timestamp = 0;
  std::vector<double> first;
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(source->next(frame, timestamp));
    first.push_back(timestamp);
  }
  EXPECT_GT(first.back(), 19 / 50.0 + 0.1);  // about half the frames went missing
  VirtualClock again_clock;
  auto again = faulty("faulty:virtual:shapes?size=64x48&fps=50&drop=0.5&fault-seed=7", again_clock);
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(again->next(frame, timestamp));
    EXPECT_DOUBLE_EQ(timestamp, first[static_cast<std::size_t>(k)]);
  }
  auto stalled = faulty("faulty:virtual:shapes?size=64x48&drop=1", clock);
  const double before = clock.now();
  auto none = stalled->next(frame, timestamp);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("every frame dropped for 1 s"), std::string::npos) << none.error().message;
  EXPECT_NEAR(clock.now() - before, 1.0, 0.05);
}

TEST(Faults, DelaysAndInjectedErrors) {
  VirtualClock clock;
  auto delayed = faulty("faulty:virtual:shapes?size=64x48&fps=10&delay-ms=250", clock);
  Frame frame;
  double timestamp = 0;
  ASSERT_TRUE(delayed->next(frame, timestamp));
  EXPECT_NEAR(clock.now(), 0.25, 1e-9);
  auto late = faulty("faulty:virtual:shapes?size=64x48&delay-ms=1500", clock);
  std::string why;
  EXPECT_EQ(dynamic_cast<LiveSource&>(*late).read(frame, timestamp, 1.0, why), ReadStatus::Timeout);
  EXPECT_NE(why.find("delayed past the deadline"), std::string::npos);

  auto erring = faulty("faulty:virtual:shapes?size=64x48&error-every=3", clock);
  auto& reader = dynamic_cast<LiveSource&>(*erring);
  std::vector<ReadStatus> seen;
  for (int k = 0; k < 6; ++k) seen.push_back(reader.read(frame, timestamp, 1.0, why));
  EXPECT_EQ(seen, (std::vector<ReadStatus>{ReadStatus::Frame, ReadStatus::Frame, ReadStatus::Transient,
                                           ReadStatus::Frame, ReadStatus::Frame, ReadStatus::Transient}));
  // next() retries a transient failure within its second: nothing shows.
  for (int k = 0; k < 6; ++k) EXPECT_TRUE(erring->next(frame, timestamp));
}

TEST(Faults, UnplugThroughTheDeviceLayerRunsTheRealErrorPath) {
  FakeRig rig;
  auto source = faulty("faulty:v4l2:/dev/video0?size=160x120&format=yuyv&unplug-at=5", rig.clock);
  ASSERT_TRUE(source);
  Frame frame;
  double timestamp = 0;
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(source->next(frame, timestamp));
  std::string why;
  EXPECT_EQ(dynamic_cast<LiveSource&>(*source).read(frame, timestamp, 1.0, why), ReadStatus::Gone);
  // The V4L2 source met ENODEV from the (faulty) kernel, as with a pulled cable.
  EXPECT_NE(why.find("VIDIOC_DQBUF: ENODEV"), std::string::npos) << why;
  EXPECT_EQ(rig.device->stats().open_fds, 1);  // still open: the caller closes it
  source.reset();
  EXPECT_EQ(rig.device->stats().open_fds, 0);
  EXPECT_EQ(rig.device->stats().mappings, 0);
}

// ---- the supervisor ----------------------------------------------------------

TEST(Supervisor, AStallShowsTheFallbackWithinASecondAndTheCameraAfter) {
  FakeRig rig;
  LogCapture log;
  auto source = supervised("v4l2:/dev/video0?size=160x120&format=yuyv", "virtual:noise", rig.clock);
  ASSERT_TRUE(source);
  EXPECT_TRUE(source->info().live);
  EXPECT_EQ(source->info().format, (FrameFormat{160, 120, ColourModel::Rgb}));
  Supervisor& supervisor = supervisor_of(*source);
  Driver drive(*source, rig.clock);
  for (int k = 0; k < 30; ++k) ASSERT_TRUE(drive.step());
  EXPECT_EQ(drive.camera, 30u);
  rig.device->stall("/dev/video0", true);
  const double stalled_at = rig.clock.now();
  ASSERT_TRUE(drive.step());
  EXPECT_EQ(drive.fallback, 1u);
  EXPECT_LE(drive.last_call - stalled_at, 2.0);  // the issue's bound
  EXPECT_NEAR(drive.last_call - stalled_at, 1.0, 0.05);
  EXPECT_EQ(supervisor.state(), Supervisor::State::Waiting);
  // The status page says what is actually playing.
  EXPECT_THAT(std::string(source->now_playing()), ::testing::HasSubstr("virtual:noise"));
  EXPECT_THAT(std::string(source->now_playing()), ::testing::HasSubstr("fallback: the camera"));
  for (int k = 0; k < 30; ++k) ASSERT_TRUE(drive.step());  // a second of fallback
  EXPECT_EQ(drive.fallback, 31u);
  rig.device->stall("/dev/video0", false);
  const double resumed_at = rig.clock.now();
  ASSERT_TRUE(drive.until([&] { return test::is_camera_frame(drive.frame); }, 100));
  EXPECT_LT(drive.last_call - resumed_at, 0.1);
  EXPECT_EQ(supervisor.state(), Supervisor::State::Live);
  EXPECT_EQ(std::string(source->now_playing()), "the camera v4l2:/dev/video0?size=160x120&format=yuyv");
  EXPECT_LE(drive.max_gap, 1.1);
  EXPECT_EQ(log.count("no frame within 1 s; showing virtual:noise 160x120"), 1) << log.text();
  EXPECT_EQ(log.count("back after"), 1) << log.text();
}

TEST(Supervisor, ACameraSilentForFiveSecondsIsReopened) {
  FakeRig rig;
  LogCapture log;
  auto source = supervised("v4l2:/dev/video0?size=160x120", "virtual:noise", rig.clock);
  ASSERT_TRUE(source);
  Driver drive(*source, rig.clock);
  ASSERT_TRUE(drive.step());
  rig.device->stall("/dev/video0", true);
  const std::uint64_t opens = rig.device->stats().opens;
  ASSERT_TRUE(drive.until([&] { return rig.device->stats().opens > opens; }, 400));
  EXPECT_NE(log.text().find("still no frame after 5 s; closing it and opening it again"), std::string::npos);
  EXPECT_EQ(rig.device->stats().open_fds, 1);  // the old one closed, the new one open
}

TEST(Supervisor, AnUnpluggedCameraIsReopenedWithBackoffAndUsedOnceBack) {
  FakeRig rig;
  LogCapture log;
  auto source = supervised("v4l2:/dev/video0?size=160x120&format=mjpeg", "virtual:shapes", rig.clock);
  ASSERT_TRUE(source);
  Supervisor& supervisor = supervisor_of(*source);
  Driver drive(*source, rig.clock);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(drive.step());
  rig.device->unplug("/dev/video0");
  const double unplugged_at = rig.clock.now();
  ASSERT_TRUE(drive.step());
  EXPECT_EQ(drive.fallback, 1u);
  EXPECT_LT(drive.last_call - unplugged_at, 0.1);  // ENODEV: at once, not after the stall second
  EXPECT_EQ(supervisor.state(), Supervisor::State::Closed);
  EXPECT_EQ(rig.device->stats().open_fds, 0);  // closed through the error paths
  // Five minutes away: the tries back off (1, 2, 4 ... 60 s), a stat a second.
  ASSERT_FALSE(drive.until([&] { return rig.clock.now() - unplugged_at >= 300; }, 100000) && drive.failed);
  EXPECT_LE(supervisor.stats().open_attempts, 11u);
  EXPECT_GE(supervisor.stats().open_attempts, 8u);
  EXPECT_NEAR(static_cast<double>(supervisor.stats().presence_checks), 300, 3);
  EXPECT_EQ(rig.device->stats().failed_opens, supervisor.stats().open_attempts);
  rig.device->replug("/dev/video0");
  const double replugged_at = rig.clock.now();
  ASSERT_TRUE(drive.until([&] { return test::is_camera_frame(drive.frame); }, 1000));
  // Within a second (the next stat), far inside the 10 s asked, despite the 60 s backoff.
  EXPECT_LE(drive.last_call - replugged_at, 1.1);
  EXPECT_EQ(supervisor.state(), Supervisor::State::Live);
  EXPECT_LE(drive.max_gap, 0.1);  // the output never paused
  EXPECT_EQ(log.count("VIDIOC_DQBUF: ENODEV (No such device); showing virtual:shapes 160x120"), 1) << log.text();
  EXPECT_EQ(log.count("back after 300"), 1) << log.text();
  EXPECT_EQ(log.count("\n"), 3) << log.text();  // negotiation, gone, back: each once
}

TEST(Supervisor, ACameraAbsentAtStartIsWaitedFor) {
  FakeCamera camera;
  camera.formats = {PixelCode::Yuyv, PixelCode::Mjpeg};
  FakeRig rig(camera);
  rig.device->unplug("/dev/video0");
  LogCapture log;
  auto source = supervised("v4l2:/dev/video0?size=320x240", "virtual:walker", rig.clock);
  ASSERT_TRUE(source);
  EXPECT_EQ(source->info().format, (FrameFormat{320, 240, ColourModel::Rgb}));  // from size=
  EXPECT_NE(log.text().find("cannot open: ENOENT (No such file or directory); starting with virtual:walker"),
            std::string::npos)
      << log.text();
  Driver drive(*source, rig.clock);
  for (int k = 0; k < 60; ++k) ASSERT_TRUE(drive.step());
  EXPECT_EQ(drive.camera, 0u);
  rig.device->replug("/dev/video0");
  ASSERT_TRUE(drive.until([&] { return test::is_camera_frame(drive.frame); }, 100));
  // A camera that cannot do what the spec asks is an error at start.
  source.reset();
  auto refused = open_supervised_source("v4l2:/dev/video0?format=bgr24&size=160x120", "", {});
  EXPECT_FALSE(refused);
}

TEST(Supervisor, WithoutAFallbackTheLastFrameIsHeld) {
  FakeRig rig;
  LogCapture log;
  auto source = supervised("v4l2:/dev/video0?size=160x120&format=rgb24", "", rig.clock);
  ASSERT_TRUE(source);
  Driver drive(*source, rig.clock);
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(drive.step());
  const Frame last = drive.frame;
  rig.device->unplug("/dev/video0");
  for (int k = 0; k < 90; ++k) {
    ASSERT_TRUE(drive.step());
    ASSERT_EQ(drive.frame.planes[0].pixels, last.planes[0].pixels) << "frame " << k;
  }
  EXPECT_LE(drive.max_gap, 1.0 / 30 + 1e-6);  // paced at the camera's rate
  EXPECT_NE(log.text().find("showing the last frame (no fallback)"), std::string::npos) << log.text();
}

TEST(Supervisor, AFileOrVirtualSpecKeepsTheOldFallback) {
  auto source = open_supervised_source("virtual:shapes?size=64x48&frames=3", "virtual:noise");
  ASSERT_TRUE(source) << source.error().message;
  EXPECT_EQ(dynamic_cast<Supervisor*>(source->get()), nullptr);
  EXPECT_FALSE((*source)->info().live);
  Frame frame;
  double timestamp = 0;
  LogCapture log;
  for (int k = 0; k < 6; ++k) EXPECT_TRUE((*source)->next(frame, timestamp));
}

// ---- the rehearsal: 1,000 cycles ----------------------------------------------

TEST(Rehearsal, AThousandUnplugReplugCyclesThroughTheRealV4l2Code) {
  FakeRig rig;
  test::ScratchDir dir;
  const std::string loop = test::write_blue_clip(dir.file("loop.y4m"), 160, 120);  // the gallery's file loop
  ASSERT_FALSE(loop.empty());
  CountingLog log({"VIDIOC_DQBUF: ENODEV", "back after", "reopening failed"});
  const auto wall_start = std::chrono::steady_clock::now();
  const int fds_at_start = test::open_fd_count();
  auto source = supervised("faulty:v4l2:/dev/video0?size=160x120&format=yuyv&unplug-at=30&replug-after=3&cycles=1000",
                           loop, rig.clock);
  ASSERT_TRUE(source);
  Supervisor& supervisor = supervisor_of(*source);
  const capture::FaultCounters* faults = capture::fault_counters(supervisor.opener());
  ASSERT_NE(faults, nullptr);
  Driver drive(*source, rig.clock);

  int fds_at_10 = -1;
  std::size_t heap_at_10 = 0;
  int max_fds = 0;
  // About 123 frames a cycle; a bound on the steps and on the wall time makes
  // a hang a failure rather than a stuck test.
  for (int steps = 0; supervisor.stats().returns < 1000 && !drive.failed; ++steps) {
    ASSERT_LT(steps, 1000 * 200) << "cycles stopped completing";
    ASSERT_TRUE(drive.step());
    if (drive.camera % 16 == 1) max_fds = std::max(max_fds, test::open_fd_count());
    if (supervisor.stats().returns == 10 && fds_at_10 < 0) {
      fds_at_10 = test::open_fd_count();
      heap_at_10 = test::heap_in_use();
    }
    ASSERT_LT(std::chrono::steady_clock::now() - wall_start, std::chrono::minutes(8)) << "hung?";
  }
  const int fds_at_1000 = test::open_fd_count();
  const std::size_t heap_at_1000 = test::heap_in_use();
  const Supervisor::Stats stats = supervisor.stats();

  EXPECT_EQ(faults->unplugs, 1000u);
  EXPECT_EQ(stats.losses, 1000u);
  EXPECT_EQ(stats.returns, 1000u);
  EXPECT_EQ(stats.stalls, 0u);  // ENODEV is met at once: no second of waiting
  // Output always flowing: every call gave a frame, never more than a frame
  // period apart (the outage is covered by the fallback at once).
  EXPECT_LE(drive.max_gap, 1.0 / 30 + 1e-6);
  EXPECT_EQ(drive.camera, stats.live_frames);
  EXPECT_GE(drive.camera, 30000u);
  EXPECT_GT(drive.fallback, 1000u * 80);  // about 3 s of fallback each time
  // Back within 10 s of the replug: away for the 3 s unplugged plus at most 10.
  EXPECT_LE(stats.longest_away, 3.0 + 10.0);
  EXPECT_LE(stats.longest_away, 3.0 + 1.1);  // in fact at the next stat
  // No leak: descriptors and heap as after the first ten cycles.
  EXPECT_EQ(fds_at_1000, fds_at_10);
  EXPECT_LE(max_fds, fds_at_start + 1 + 4 + 2);
  EXPECT_LT(heap_at_1000, heap_at_10 + 256 * 1024) << heap_at_10 << " -> " << heap_at_1000;
  // Each transition logged once.
  EXPECT_EQ(log.sink().count(0), 1000);
  EXPECT_EQ(log.sink().count(1), 1000);
  EXPECT_EQ(log.sink().count(2), 0);  // reopen failures are debug, not warnings
  source.reset();
  EXPECT_EQ(rig.device->stats().open_fds, 0);
  EXPECT_EQ(rig.device->stats().mappings, 0);
  EXPECT_EQ(rig.device->stats().buffers, 0);
  EXPECT_EQ(test::open_fd_count(), fds_at_start);
  std::printf(
      "[ rehearsal ] 1000 cycles: %llu camera + %llu fallback frames, %.0f s of virtual time in %.1f s, "
      "longest away %.2f s, %llu reopen tries\n",
      static_cast<unsigned long long>(drive.camera), static_cast<unsigned long long>(drive.fallback), rig.clock.now(),
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count(), stats.longest_away,
      static_cast<unsigned long long>(stats.open_attempts));
}

// ---- in real time ------------------------------------------------------------

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
}

TEST(RealTime, StallUnplugAndReplugOnTheWallClock) {
  SteadyClock clock;
  FakeRig rig({}, &clock);
  LogCapture log;
  auto source = supervised("v4l2:/dev/video0?size=160x120&format=yuyv&fps=30", "virtual:shapes", clock);
  ASSERT_TRUE(source);
  Driver drive(*source, clock);
  // Half a second of camera.
  ASSERT_TRUE(drive.until([&] { return clock.now() > 0.5; }, 1000));
  EXPECT_EQ(drive.fallback, 0u);

  // Frames stop: the fallback within 2 s (the stall second and a frame).
  rig.device->stall("/dev/video0", true);
  double at = clock.now();
  ASSERT_TRUE(drive.until([&] { return !test::is_camera_frame(drive.frame); }, 100));
  const double to_fallback = clock.now() - at;
  EXPECT_LE(to_fallback, 2.0);
  EXPECT_GE(to_fallback, 0.9);

  // Unplugged for 3 s: the output flows, the retries cost < 5 % of a core.
  rig.device->stall("/dev/video0", false);
  ASSERT_TRUE(drive.until([&] { return test::is_camera_frame(drive.frame); }, 100));
  rig.device->unplug("/dev/video0");
  at = clock.now();
  const double cpu_before = cpu_seconds();
  ASSERT_TRUE(drive.until([&] { return clock.now() - at >= 3.0; }, 1000));
  const double cpu = (cpu_seconds() - cpu_before) / (clock.now() - at);
  EXPECT_LT(cpu, 0.05) << "CPU share while the camera is away";
  EXPECT_EQ(supervisor_of(*source).state(), Supervisor::State::Closed);

  // Back: the camera within 10 s of its return, without a restart.
  rig.device->replug("/dev/video0");
  at = clock.now();
  ASSERT_TRUE(drive.until([&] { return test::is_camera_frame(drive.frame); }, 400));
  const double to_camera = clock.now() - at;
  EXPECT_LE(to_camera, 10.0);
  EXPECT_LE(drive.max_gap, 1.5);
  std::printf(
      "[ real time ] fallback %.2f s after the stall, camera %.2f s after the replug, "
      "%.1f %% CPU while away, longest gap %.2f s\n",
      to_fallback, to_camera, cpu * 100, drive.max_gap);
}

// ---- end to end --------------------------------------------------------------

TEST(RunWithFaults, StfxRunRidesThroughAnUnplug) {
  test::ScratchDir dir;
  const std::string config = dir.file("piece.toml");
  test::write_file(config, R"(
[source]
spec = "faulty:virtual:shapes?size=64x48&fps=30&unplug-at=15&replug-after=1"
fallback = "virtual:noise"
[buffer]
frames = 8
)");
  const auto result = test::run_stfx("run '" + config + "' --frames 75");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("faulty: virtual:shapes?size=64x48&fps=30 unplugged (a rehearsal); showing "
                               "virtual:noise 64x48"),
            std::string::npos)
      << result.output;
  EXPECT_NE(result.output.find("back after"), std::string::npos) << result.output;
}

}  // namespace
}  // namespace stfx
