// Internal latency of `stfx run`: from a frame entering the runtime (the
// moment the source's next() returns it) to its output frame leaving the
// renderer (handed to the sink), at 1280x720 on the software renderer,
// through the real run loop (run_piece: the config stat, ingest into a
// 240-frame rolling buffer, presence, the effect, the crossfade logic).
//
// The source is paced like a camera: frames of a virtual scene made ahead and
// released at their real time (so making them costs nothing here),
// and the loop runs on the real clock, dropping frames when late, as in a
// gallery. The effect's own delay (the past a time map shows) is content, not
// latency: it is not in these numbers. Target: <= 5 ms. The visitor pieces
// (freeze, echo, remove) watch the walking figure with the tracker on (its
// cost is in their latency, and in the split's ingest); their target is the
// frame budget, p99 <= 33 ms at 30 fps.
//
//   latency_bench [--frames N] [--fps F] [--threads T] [--prewarm MS] [--unpaced] [--piece NAME]...
//                 [--target NAME]
//
// --target pins the portable (Highway) kernels to one SIMD target this CPU
// runs (e.g. SCALAR: the scalar delay blend), to compare against the best.
//
// Prints the median, p90, p99 and max per piece over N output frames (the
// first 30 left out as warm-up: the prefill of the buffer, first touches),
// the frames dropped after the warm-up, the process's CPU time (all threads,
// getrusage) per output frame after the warm-up and as a share of one core,
// how many waits found the team spinning (render.prewarm, --prewarm: the
// config's default when not given, 0: off), and the median split into the
// buffer's ingest, the effect's render (and its p99) and the loop's own share
// (from the same piece stepped by hand, back to back: the team never sleeps).
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "control/config.h"
#include "control/controller.h"
#include "control/piece.h"
#include "control/run_loop.h"
#include "live/clock.h"
#include "presence/tracker.h"
#include "sampling/resampler.h"
#include "software/software_renderer.h"
#include "sources.h"

namespace {

using namespace stfx;
using Steady = std::chrono::steady_clock;

constexpr int kWarmUp = 30;

// A camera: 64 frames of `inner` made up front (so making them costs nothing
// while measuring), cycled, each released at its timestamp; notes when
// next() returned.
class PacedSource final : public FrameSource {
 public:
  PacedSource(std::unique_ptr<FrameSource> inner, bool paced) : paced_(paced) {
    info_ = inner->info();
    info_.live = true;
    for (int k = 0; k < 64; ++k) {
      Frame frame;
      frame.allocate(info_.format);
      double ignored = 0.0;
      auto more = inner->next(frame, ignored);
      if (!more || !*more) break;
      frames_.push_back(std::move(frame));
    }
  }
  [[nodiscard]] const SourceInfo& info() const override { return info_; }
  [[nodiscard]] std::int64_t delivered() const { return index_; }
  Result<bool> next(Frame& frame, double& timestamp) override {
    if (frames_.empty()) return false;
    const Frame& from = frames_[static_cast<std::size_t>(index_) % frames_.size()];
    for (int p = 0; p < from.format.plane_count(); ++p) {
      const auto& src = from.planes[static_cast<std::size_t>(p)].pixels;
      std::memcpy(frame.planes[static_cast<std::size_t>(p)].pixels.data(), src.data(), src.size());
    }
    timestamp = static_cast<double>(index_++) / info_.fps;
    if (paced_) {
      if (index_ == 1) start_ = Steady::now();
      std::this_thread::sleep_until(
          start_ + std::chrono::duration_cast<Steady::duration>(std::chrono::duration<double>(timestamp)));
    }
    returned_at = Steady::now();
    return true;
  }
  Steady::time_point returned_at;

 private:
  SourceInfo info_;
  std::vector<Frame> frames_;
  bool paced_ = true;
  std::int64_t index_ = 0;
  Steady::time_point start_;
};

// CPU seconds of the whole process (every thread), and the wall clock.
struct Usage {
  double cpu = 0.0;
  Steady::time_point wall;
  static Usage now() {
    rusage r{};
    getrusage(RUSAGE_SELF, &r);
    auto seconds = [](const timeval& tv) {
      return static_cast<double>(tv.tv_sec) + 1e-6 * static_cast<double>(tv.tv_usec);
    };
    return {seconds(r.ru_utime) + seconds(r.ru_stime), Steady::now()};
  }
};

class TimingSink final : public FrameSink {
 public:
  explicit TimingSink(const PacedSource& source, std::size_t frames) : source_(source) { latencies.reserve(frames); }
  Result<void> write(const Frame& /*frame*/) override {
    latencies.push_back(std::chrono::duration<double, std::milli>(Steady::now() - source_.returned_at).count());
    if (latencies.size() == static_cast<std::size_t>(kWarmUp)) {
      warm_input = source_.delivered();
      warm_usage = Usage::now();
    }
    return {};
  }
  std::int64_t warm_input = 0;  // frames the source had delivered when the warm-up ended
  Usage warm_usage;             // and the CPU time then
  Usage end_usage;
  Result<void> finish() override {
    end_usage = Usage::now();
    return {};
  }
  std::vector<double> latencies;

 private:
  const PacedSource& source_;
};

Result<std::unique_ptr<PresenceProvider>> no_presence(const Config& /*config*/) {
  return std::unique_ptr<PresenceProvider>(std::make_unique<NoPresence>());
}

// The piece's own tracker when it asks for one (the visitor pieces), as
// `stfx run` makes it; nobody otherwise.
Result<std::unique_ptr<PresenceProvider>> piece_presence(const Config& config) {
  if (config.presence.mode == PresenceMode::Tracker) return make_tracker_presence(config.presence.tracker);
  return no_presence(config);
}

double percentile(std::vector<double> sorted, double p) {
  if (sorted.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::llround(p * static_cast<double>(sorted.size() - 1)));
  return sorted[std::min(k, sorted.size() - 1)];
}

struct BenchPiece {
  const char* name;
  const char* toml;
  const char* scene = "shapes";  // the virtual scene it watches
};

int measure(const BenchPiece& piece, int frames, double fps, int threads, double prewarm_ms, bool paced) {
  // One folder per process: the loop watches the file, and another bench's
  // rewrite of a shared one would reload the piece with the file's settings.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("stfx-latency-bench-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / (std::string(piece.name) + ".toml")).string();
  std::ofstream(path) << piece.toml;
  auto config = load_config(path);
  if (!config) {
    std::fprintf(stderr, "latency_bench: %s\n", config.error().message.c_str());
    return 1;
  }
  config->render.threads = threads;
  if (prewarm_ms >= 0.0) config->render.prewarm = prewarm_ms / 1000.0;
  char spec[128];
  std::snprintf(spec, sizeof spec, "virtual:%s?size=1280x720&fps=%g", piece.scene, fps);
  auto inner = open_source(spec);
  if (!inner) {
    std::fprintf(stderr, "latency_bench: %s\n", inner.error().message.c_str());
    return 1;
  }
  PacedSource source(std::move(inner.value()), paced);
  TimingSink sink(source, static_cast<std::size_t>(frames + kWarmUp));
  SoftwareRenderer renderer;
  RunOptions options;
  options.renderer = &renderer;
  options.max_frames = frames + kWarmUp;
  options.quiet = true;
  WarmCounters warm;
  options.warm = &warm;
  SteadyClock steady;
  VirtualClock unpaced;
  Clock& clock = paced ? static_cast<Clock&>(steady) : static_cast<Clock&>(unpaced);
  auto stats = run_piece(*config, source, sink, clock, piece_presence, options);
  if (!stats) {
    std::fprintf(stderr, "latency_bench: %s\n", stats.error().message.c_str());
    return 1;
  }
  std::vector<double> kept(sink.latencies.begin() + std::min<std::ptrdiff_t>(kWarmUp, std::ssize(sink.latencies)),
                           sink.latencies.end());
  std::sort(kept.begin(), kept.end());
  // Dropped after the warm-up (the start drops a few: the first frame fills
  // the whole buffer, hundreds of MB, while the camera goes on).
  const std::int64_t dropped = source.delivered() - sink.warm_input - static_cast<std::int64_t>(kept.size());
  const double cpu = sink.end_usage.cpu - sink.warm_usage.cpu;
  const double wall = std::chrono::duration<double>(sink.end_usage.wall - sink.warm_usage.wall).count();
  const double cpu_ms_per_frame = kept.empty() ? 0.0 : 1000.0 * cpu / static_cast<double>(kept.size());

  // The same piece stepped by hand, for the split: ingest into the buffer and
  // the effect's render; the rest of the latency is the loop's own.
  std::vector<double> ingest_ms;
  std::vector<double> render_ms;
  {
    auto made = stfx::Piece::create(*config, source.info().format, renderer);
    if (!made) {
      std::fprintf(stderr, "latency_bench: %s\n", made.error().message.c_str());
      return 1;
    }
    stfx::Piece& direct = *made.value();
    PacedSource replay(std::move(open_source(spec).value()), false);
    Frame in;
    in.allocate(replay.info().format);
    Frame out;
    out.allocate(replay.info().format);
    auto presence = piece_presence(*config);
    if (!presence) return 1;
    PresenceSnapshot seen;
    double ts = 0.0;
    for (int k = 0; k < 300; ++k) {
      (void)replay.next(in, ts);
      const auto a = Steady::now();
      if (!direct.ingest(in)) return 1;
      (*presence)->on_frame(in, ts);
      (*presence)->current(ts, seen);
      const auto b = Steady::now();
      (void)direct.render(ts, 1.0 / fps, LocalTime{0, 43200.0 + ts}, seen, out);
      const auto c = Steady::now();
      if (k < kWarmUp) continue;
      ingest_ms.push_back(std::chrono::duration<double, std::milli>(b - a).count());
      render_ms.push_back(std::chrono::duration<double, std::milli>(c - b).count());
    }
    std::sort(ingest_ms.begin(), ingest_ms.end());
    std::sort(render_ms.begin(), render_ms.end());
  }
  std::printf(
      "%-12s %5zu frames  median %6.2f ms  p90 %6.2f  p99 %6.2f  max %6.2f  dropped %lld | "
      "cpu %.2f ms/frame (%.0f%% of a core) | warm %lld/%lld | "
      "median split (stepped apart, approximate): ingest %.2f + render %.2f (p99 %.2f), rest %.2f ms\n",
      piece.name, kept.size(), percentile(kept, 0.5), percentile(kept, 0.9), percentile(kept, 0.99),
      kept.empty() ? 0.0 : kept.back(), static_cast<long long>(dropped), cpu_ms_per_frame,
      wall > 0.0 ? 100.0 * cpu / wall : 0.0, static_cast<long long>(warm.warm.load()),
      static_cast<long long>(warm.waits.load()), percentile(ingest_ms, 0.5), percentile(render_ms, 0.5),
      percentile(render_ms, 0.99),
      std::max(0.0, percentile(kept, 0.5) - percentile(ingest_ms, 0.5) - percentile(render_ms, 0.5)));
  std::fflush(stdout);
  std::filesystem::remove(path);
  std::error_code ignored;
  std::filesystem::remove(dir, ignored);  // when empty
  return 0;
}

}  // namespace

int run_bench(int argc, char** argv) {
  int frames = 1200;
  double fps = 30.0;
  int threads = 0;
  double prewarm_ms = -1.0;  // < 0: the config's default
  bool paced = true;
  std::vector<std::string> only;  // --piece: these pieces only
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    auto value = [&]() -> const char* { return k + 1 < argc ? argv[++k] : ""; };
    if (arg == "--frames") {
      frames = std::max(1, std::atoi(value()));
    } else if (arg == "--fps") {
      fps = std::atof(value());
    } else if (arg == "--threads") {
      threads = std::max(0, std::atoi(value()));
    } else if (arg == "--prewarm") {
      prewarm_ms = std::max(0.0, std::atof(value()));
    } else if (arg == "--unpaced") {
      paced = false;
    } else if (arg == "--piece") {
      only.emplace_back(value());
    } else if (arg == "--target") {
      const std::string target = value();
      use_portable_kernel_target(target);
      if (portable_kernel_target() != target) {
        std::fprintf(stderr, "latency_bench: --target: '%s' is not a target this CPU runs\n", target.c_str());
        return 2;
      }
    } else {
      std::fprintf(
          stderr,
          "usage: latency_bench [--frames N] [--fps F] [--threads T] [--prewarm MS] [--unpaced] [--piece NAME]... "
          "[--target NAME]\n");
      return 2;
    }
  }
  if (!(fps > 0.0)) fps = 30.0;
  const BenchPiece pieces[] = {
      {"passthrough", "[buffer]\nframes = 240\n[[scene]]\nname = \"pass\"\nduration = \"1h\"\n"},
      {"time-map",
       "[buffer]\nframes = 240\n[[scene]]\nname = \"radial\"\neffect = \"time-map\"\nduration = \"1h\"\n"
       "[scene.time_map]\ngenerator = \"radial\"\n"},
      {"time-map-30",
       "[buffer]\nframes = 240\n[[scene]]\nname = \"ramp\"\neffect = \"time-map\"\nduration = \"1h\"\n"
       "[scene.time_map]\ngenerator = \"horizontal\"\ndepth = 30\n"},
      {"liquid-time",
       "[buffer]\nframes = 240\n[[scene]]\nname = \"pond\"\neffect = \"liquid-time\"\nduration = \"1h\"\n"},
      // The visitor effect on the walking figure, followed by the tracker
      // (issue 18: p99 <= 33 ms at 720p30 on 2 cores).
      {"freeze",
       "[buffer]\nframes = 240\n[presence]\nmode = \"tracker\"\n[[scene]]\nname = \"statues\"\n"
       "effect = \"visitors\"\nduration = \"1h\"\n[scene.visitors]\nmode = \"freeze\"\nevery = 1.5\nhold = 2\n",
       "walker"},
      {"echo",
       "[buffer]\nframes = 240\n[presence]\nmode = \"tracker\"\n[[scene]]\nname = \"echoes\"\n"
       "effect = \"visitors\"\nduration = \"1h\"\n[scene.visitors]\nmode = \"echo\"\ncopies = 3\nspacing = 12\n",
       "walker"},
      {"remove",
       "[buffer]\nframes = 240\n[presence]\nmode = \"tracker\"\n[[scene]]\nname = \"vanish\"\n"
       "effect = \"visitors\"\nduration = \"1h\"\n[scene.visitors]\nmode = \"remove\"\n",
       "walker"},
  };
  char prewarm[32];
  std::snprintf(prewarm, sizeof prewarm, prewarm_ms < 0.0 ? "default" : "%g ms", prewarm_ms);
  std::printf(
      "latency_bench: 1280x720 RGB, software renderer, %s at %g fps, threads %d (0 = every core: %u), prewarm %s, "
      "portable kernels %s\n",
      paced ? "paced like a camera" : "unpaced", fps, threads, std::thread::hardware_concurrency(), prewarm,
      portable_kernel_target().c_str());
  for (const BenchPiece& piece : pieces) {
    if (!only.empty() && std::find(only.begin(), only.end(), piece.name) == only.end()) continue;
    if (measure(piece, frames, fps, threads, prewarm_ms, paced) != 0) return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run_bench(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "latency_bench: %s\n", e.what());
    return 1;
  }
}
