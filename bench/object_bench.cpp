// Issue 18's numbers on the bundled car clip (tests/data/media, 768x432 RGB,
// its first 300 frames), 2 threads:
//   BM_SegmentOneBox: segment_object from one box on the car (the issue
//     asks <= 30 s);
//   BM_EffectVsPlane/EFFECT: per output frame, an object effect (the car's
//     mask from that segmentation) beside a plain plane render of the same
//     frame (the flat plane t = k through FrameSampler on the software
//     renderer), alternating in one loop so that both see the same machine;
//     counters effect_ms, plane_ms and speed = plane_ms / effect_ms (the
//     issue asks >= 0.5). A fixed camera, and a made-up pan (the moving
//     camera's paths: copies and plates resampled linearly).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/fnv_hash.h"
#include "geometry/plane.h"
#include "io/format.h"
#include "io/load.h"
#include "sampling/frame_sampler.h"
#include "segment/camera_motion.h"
#include "segment/object_compositor.h"
#include "segment/object_effect.h"
#include "segment/segment.h"
#include "software/software_renderer.h"
#include "volume.h"

namespace {

using namespace stfx;

// STFX_BENCH_THREADS overrides (1: a measure less shaken by a shared machine).
const int kThreads = [] {
  const char* text = std::getenv("STFX_BENCH_THREADS");
  return text != nullptr && std::atoi(text) > 0 ? std::atoi(text) : 2;
}();
constexpr std::size_t kFrames = 300;

std::string clip_path() {
  return std::string(STFX_SOURCE_DIR) + "/tests/data/media/car-detection.mp4";
}

std::optional<Clip> load(VoxelOrder order) {
  MemoryBudget budget = MemoryBudget::from_physical_ram(0.9);
  auto reader = open_reader(clip_path(), {});
  if (!reader) return std::nullopt;
  FrameRange range;
  range.end = kFrames;
  auto clip = load_clip(**reader, clip_path(), range, budget, {}, order);
  if (!clip) return std::nullopt;
  return std::move(*clip);
}

const Clip* rows_clip() {
  static std::optional<Clip> clip = load(VoxelOrder::Rows);
  return clip ? &*clip : nullptr;
}

std::vector<Seed> car_seed() {
  auto seed = parse_seed("--box", "330,130,40,40@81");
  return {*seed};
}

const ObjectMask* car_mask() {
  static std::optional<ObjectMask> mask;
  if (!mask && rows_clip() != nullptr) {
    MemoryBudget budget = MemoryBudget::from_physical_ram(0.9);
    SegmentOptions options;
    options.threads = kThreads;
    auto made = segment_object(rows_clip()->components.front().view(), car_seed(), options, budget);
    if (made) mask = std::move(*made);
  }
  return mask ? &*mask : nullptr;
}

void BM_SegmentOneBox(benchmark::State& state) {
  const Clip* clip = rows_clip();
  if (clip == nullptr) {
    state.SkipWithError("the car clip did not load");
    return;
  }
  for (auto _ : state) {
    MemoryBudget budget = MemoryBudget::from_physical_ram(0.9);
    SegmentOptions options;
    options.threads = kThreads;
    auto mask = segment_object(clip->components.front().view(), car_seed(), options, budget);
    if (!mask) state.SkipWithError(mask.error().message.c_str());
    benchmark::DoNotOptimize(mask);
  }
  state.counters["frames"] = static_cast<double>(clip->depth());
}

// STFX_BENCH_HASHES=1: each output frame's FNV-1a hash on stderr
// ("H EFFECT MOVING FRAME HASH"), to check that a faster build gives the
// same bytes (run both, sort -u, compare).
const bool print_hashes = std::getenv("STFX_BENCH_HASHES") != nullptr;
void print_hash(const std::string& text, bool moving, int k, const std::vector<std::uint8_t>& bytes) {
  std::fprintf(stderr, "H %s %d %d %016llx\n", text.c_str(), moving ? 1 : 0, k,
               static_cast<unsigned long long>(fnv1a64(bytes)));
}

void effect_vs_plane(benchmark::State& state, const std::string& text, bool moving) {
  const Clip* clip = rows_clip();
  const ObjectMask* mask = car_mask();
  if (clip == nullptr || mask == nullptr) {
    state.SkipWithError("the car clip did not load or segment");
    return;
  }
  const VolumeView view = clip->components.front().view();
  auto effect = parse_object_effect(text);
  MemoryBudget budget = MemoryBudget::from_physical_ram(0.9);
  // "Moving": the cost of a moving camera's paths (copies and plates
  // resampled linearly), with a made-up pan of 1.3 px a frame; the clip's
  // own camera is fixed.
  CameraMotion motion;
  if (moving) {
    for (int t = 0; t < view.depth; ++t) motion.to_reference.push_back({1, 0, 1.3 * t, 0, 1, 0, 0, 0, 1});
  }
  if (!effect) {
    state.SkipWithError("bad effect");
    return;
  }
  CompositorOptions options;
  options.threads = kThreads;
  auto compositor = ObjectCompositor::create(view, mask->voxels, motion, options, budget);
  if (!compositor) {
    state.SkipWithError(compositor.error().message.c_str());
    return;
  }
  // The plane render's own copy of the clip, in the order it samples fastest.
  static std::unique_ptr<SoftwareRenderer> renderer;
  if (!renderer) {
    auto strips = load(fastest_voxel_order(Interpolation::Linear, 3));
    renderer = std::make_unique<SoftwareRenderer>();
    if (!strips || !renderer->adopt(std::move(strips->components.front()))) {
      state.SkipWithError("the plane renderer did not take the clip");
      return;
    }
  }
  const FrameFormat format = clip->format;
  FrameSampler sampler({renderer.get()}, format, format, Interpolation::Linear, 0, kThreads);
  Frame frame;
  frame.allocate(format);
  std::vector<std::uint8_t> out(format.frame_bytes());
  const ObjectSpan span{mask->first, mask->last, mask->depth};
  double effect_seconds = 0;
  double plane_seconds = 0;
  std::int64_t frames = 0;
  // The fastest sweep of each: a shared machine only ever adds time.
  double effect_fastest = 1e30;
  double plane_fastest = 1e30;
  for (auto _ : state) {
    double effect_sweep = 0;
    double plane_sweep = 0;
    // The frames where the object is: an effect costs nothing elsewhere.
    for (int k = span.first; k <= span.last; ++k) {
      const auto a = std::chrono::steady_clock::now();
      compositor->compose(*effect, span, k, out.data());
      const auto b = std::chrono::steady_clock::now();
      (void)sampler.sample(plane_from_axes({0, 0, static_cast<double>(k)}, {1, 0, 0}, {0, 1, 0}), frame);
      const auto c = std::chrono::steady_clock::now();
      effect_sweep += std::chrono::duration<double>(b - a).count();
      plane_sweep += std::chrono::duration<double>(c - b).count();
      ++frames;
      if (print_hashes) print_hash(text, moving, k, out);
      benchmark::DoNotOptimize(out.data());
      benchmark::DoNotOptimize(frame.planes[0].pixels.data());
    }
    effect_seconds += effect_sweep;
    plane_seconds += plane_sweep;
    effect_fastest = std::min(effect_fastest, effect_sweep);
    plane_fastest = std::min(plane_fastest, plane_sweep);
  }
  const double per_sweep = span.last - span.first + 1;
  state.counters["effect_min_ms"] = effect_fastest * 1e3 / per_sweep;
  state.counters["plane_min_ms"] = plane_fastest * 1e3 / per_sweep;
  state.counters["speed_min"] = plane_fastest / effect_fastest;
  state.counters["effect_ms"] = effect_seconds * 1e3 / static_cast<double>(frames);
  state.counters["plane_ms"] = plane_seconds * 1e3 / static_cast<double>(frames);
  state.counters["speed"] = plane_seconds / effect_seconds;
}

void BM_EffectVsPlane(benchmark::State& state, const char* text, bool moving) {
  effect_vs_plane(state, text, moving);
}

BENCHMARK(BM_SegmentOneBox)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1)->Repetitions(3);
BENCHMARK_CAPTURE(BM_EffectVsPlane, standstill, "standstill@81", false)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_EffectVsPlane, remove, "remove", false)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_EffectVsPlane, reverse, "reverse", false)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_EffectVsPlane, echo, "echo:3,4", false)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_EffectVsPlane, speed, "speed:2", false)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_EffectVsPlane, standstill_moving, "standstill@81", true)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_EffectVsPlane, echo_moving, "echo:3,4", true)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_EffectVsPlane, remove_moving, "remove", true)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_EffectVsPlane, reverse_moving, "reverse", true)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_EffectVsPlane, speed_moving, "speed:2", true)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::AddCustomContext("cpu_simd_flags", bench::cpu_simd_flags());
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
