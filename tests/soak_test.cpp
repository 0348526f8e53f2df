// The accelerated soak: a million small frames through the whole `stfx run`
// pipeline (virtual source, config file watched and edited every 50,000
// frames, i.e. hot reloads, three effects in a looping playlist with
// crossfades and animation, a scripted visitor, opening hours that close and
// reopen) under the virtual clock, which never waits. At 30 fps that is about
// 9 hours of an installation's day in a minute or two.
// What months in a gallery would show as a slow leak shows here as growth:
// resident memory after the first 10 % may grow by less than 1 %, and the
// number of open file descriptors may not change at all.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "control/config.h"
#include "control/run_loop.h"
#include "live/clock.h"
#include "presence/scripted_presence.h"
#include "run_support.h"
#include "sources.h"
#include "test_support.h"

// ASan keeps freed blocks in a quarantine and maps shadow memory as it goes,
// so resident memory grows by design there, and a million frames take many
// times longer: the soak measures the plain build only.
#if defined(__SANITIZE_ADDRESS__)
#define STFX_SOAK_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define STFX_SOAK_UNDER_ASAN 1
#endif
#endif

namespace stfx {
namespace {

namespace fs = std::filesystem;

constexpr std::int64_t kFrames = 1000000;
constexpr std::int64_t kSampleEvery = 1000;
constexpr std::int64_t kEditEvery = 50000;
constexpr double kFps = 30.0;
constexpr double kRunSeconds = static_cast<double>(kFrames) / kFps;  // ~9.3 h

// Resident set size in bytes (/proc/self/statm, second field, in pages).
std::int64_t resident_bytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return -1;
  long long size = 0;
  long long resident = -1;
  const int got = std::fscanf(f, "%lld %lld", &size, &resident);
  std::fclose(f);
  if (got != 2) return -1;
  return resident * static_cast<std::int64_t>(sysconf(_SC_PAGESIZE));
}

// Open file descriptors, the one the listing itself holds not counted.
int open_fds() {
  std::error_code ec;
  int count = 0;
  for (fs::directory_iterator it("/proc/self/fd", ec), end; !ec && it != end; it.increment(ec)) ++count;
  return ec ? -1 : count - 1;
}

// Hashes every output frame into one running value (keeping a hash per frame
// would itself grow by 8 MB over the run).
class RunningHashSink final : public FrameSink {
 public:
  Result<void> write(const Frame& frame) override {
    const std::uint64_t h = frame_hash(frame);
    if (frames == 0) first = h;
    if (h != first) ++differing;
    combined = (combined ^ h) * 1099511628211ULL;
    ++frames;
    return {};
  }
  Result<void> finish() override {
    ++finished;
    return {};
  }
  std::uint64_t combined = 1469598103934665603ULL;
  std::uint64_t first = 0;
  std::int64_t frames = 0;
  std::int64_t differing = 0;
  int finished = 0;
};

// One visitor wandering the room for the whole run: a key every 5 minutes.
std::string visitor_keys() {
  std::string keys = "keys = [";
  int k = 0;
  for (double at = 0.0; at <= kRunSeconds + 300.0; at += 300.0, ++k) {
    const double x = (k % 2 == 0) ? 0.15 : 0.85;
    const double y = (k % 3 == 0) ? 0.2 : ((k % 3 == 1) ? 0.5 : 0.8);
    char key[64];
    std::snprintf(key, sizeof key, "%s[%.0f, %.2f, %.2f]", k == 0 ? "" : ", ", at, x, y);
    keys += key;
  }
  return keys + "]\n";
}

// Starts a minute before opening; closes for lunch (11:00-12:00, around 22 %
// of the run) and at 17:00 (86 %): closing and reopening happen after the
// first 10 %, where growth is measured. `edit` alternates a value so that
// each rewrite is a real reload.
//
// One thread: on 32x18 frames the fork and join of an OpenMP parallel region
// costs more than the frame (with 2 threads ~90 % of the time went to
// libgomp's spinning workers), and the output does not depend on the thread
// count (golden_replay_test, run_loop_test).
std::string piece_toml(int edit) {
  return R"(
[buffer]
frames = 30
[render]
threads = 1
[presence]
mode = "script"
[[presence.script]]
)" + visitor_keys() +
         R"(
[[scene]]
name = "ramp"
effect = "time-map"
duration = 60
transition = 5
[scene.time_map]
generator = "radial"
shutter = 2
[[scene.animate]]
param = "gain"
keys = [[0, 0.2], [30, 1], [60, 0.2]]
[[scene]]
name = "pond"
effect = "liquid-time"
duration = 90
transition = 5
[scene.liquid]
depth = 25
radius = 0.3
attack = 0.1
relax = 0.5
diffusion = 0.3
ripple = )" +
         std::string(edit % 2 == 0 ? "0.4" : "0.3") + R"(
field_divisor = 4
[[scene]]
name = "lean"
effect = "planes"
duration = 45
transition = 5
[scene.planes]
mode = "parallel"
front = { age = 12, tilt_x = 16, tilt_y = -6 }
slices = 9
step = 1.5
cycle = "ping-pong"
[[scene.animate]]
param = "front.tilt_x"
keys = [[0, -12], [45, 12]]
[playlist]
loop = true
[schedule]
open = ["09:00-11:00", "12:00-17:00"]
idle = "black"
[clock]
virtual_start = "2026-12-14T08:59:00"
)";
}

Result<std::unique_ptr<PresenceProvider>> scripted(const Config& config) {
  return make_scripted_presence(config.presence.script);
}

struct Samples {
  std::int64_t rss_at_tenth = -1;  // after 10 % of the frames
  std::int64_t rss_max_after = -1;
  std::int64_t rss_first = -1;
  std::int64_t rss_last = -1;
  int fds_first = -1;
  int fds_min = 1 << 30;
  int fds_max = -1;
  std::int64_t samples = 0;
};

TEST(Soak, MillionFramesKeepResidentMemoryAndOpenFilesFlat) {
#ifdef STFX_SOAK_UNDER_ASAN
  GTEST_SKIP() << "built with AddressSanitizer: its quarantine and shadow memory grow resident memory by design "
                  "and a million frames would take many times longer; the soak runs in the plain build";
#endif
  test::ScratchDir dir;
  const std::string path = dir.file("soak.toml");
  test::write_file(path, piece_toml(0));
  auto config = load_config(path);
  ASSERT_TRUE(config) << config.error().message;
  ASSERT_EQ(config->scenes.size(), 3U);

  auto source = open_source("virtual:shapes?size=32x18&fps=30");
  ASSERT_TRUE(source) << source.error().message;
  RunningHashSink sink;
  VirtualClock clock;
  const int fds_before = open_fds();

  Samples s;
  RunOptions options = test::software_run();
  options.max_frames = kFrames;
  options.quiet = true;
  options.watch_config = true;  // one stat() per frame, as in a gallery
  int edits = 0;
  options.after_frame = [&](std::int64_t index) {
    const std::int64_t done = index + 1;
    if (done % kEditEvery == 0 && done < kFrames) test::write_file(path, piece_toml(++edits));
    if (done != 1 && done % kSampleEvery != 0) return;
    const std::int64_t rss = resident_bytes();
    const int fds = open_fds();
    if (done == 1) {
      s.rss_first = rss;
      s.fds_first = fds;
    }
    if (done == kFrames / 10) s.rss_at_tenth = rss;
    if (done > kFrames / 10) s.rss_max_after = std::max(s.rss_max_after, rss);
    s.rss_last = rss;
    s.fds_min = std::min(s.fds_min, fds);
    s.fds_max = std::max(s.fds_max, fds);
    ++s.samples;
  };

  const auto start = std::chrono::steady_clock::now();
  auto stats = run_piece(*config, *source.value(), sink, clock, scripted, options);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(stats) << stats.error().message;
  const int fds_after = open_fds();

  std::printf("soak: %lld frames (%.1f h virtual) in %.1f s wall (%.1f us/frame)\n",
              static_cast<long long>(stats->frames_out), kRunSeconds / 3600.0, wall,
              wall * 1e6 / static_cast<double>(std::max<std::int64_t>(stats->frames_out, 1)));
  std::printf("soak: resident %.2f MiB at frame 1, %.2f MiB at 10 %%, at most %.2f MiB after, %.2f MiB at the end\n",
              static_cast<double>(s.rss_first) / 1048576.0, static_cast<double>(s.rss_at_tenth) / 1048576.0,
              static_cast<double>(s.rss_max_after) / 1048576.0, static_cast<double>(s.rss_last) / 1048576.0);
  std::printf("soak: open fds %d before, %d..%d during, %d after\n", fds_before, s.fds_min, s.fds_max, fds_after);

  // The whole run happened: every frame in and out, none dropped, every edit
  // reloaded.
  EXPECT_EQ(stats->frames_in, kFrames);
  EXPECT_EQ(stats->frames_out, kFrames);
  EXPECT_EQ(stats->dropped, 0);
  EXPECT_EQ(edits, kFrames / kEditEvery - 1);
  EXPECT_EQ(stats->reloads, edits);
  EXPECT_EQ(stats->rejected_reloads, 0);
  EXPECT_EQ(sink.frames, kFrames);
  EXPECT_EQ(sink.finished, 1);
  EXPECT_GT(sink.differing, kFrames / 2) << "the pictures should keep changing";
  ASSERT_EQ(s.samples, kFrames / kSampleEvery + 1);

  // Memory: flat after the warm-up (buffers filled, every scene, the closed
  // state and a reload seen once).
  ASSERT_GT(s.rss_at_tenth, 0) << "/proc/self/statm unreadable";
  EXPECT_LT(static_cast<double>(s.rss_max_after), static_cast<double>(s.rss_at_tenth) * 1.01)
      << "resident memory grew from " << s.rss_at_tenth << " to " << s.rss_max_after << " bytes after 10 %";

  // Files: not one descriptor opened and left open, during or after.
  ASSERT_GE(s.fds_first, 0) << "/proc/self/fd unreadable";
  EXPECT_EQ(s.fds_min, s.fds_first);
  EXPECT_EQ(s.fds_max, s.fds_first);
  EXPECT_EQ(fds_after, fds_before);
}

}  // namespace
}  // namespace stfx
