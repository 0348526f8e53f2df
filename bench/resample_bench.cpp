// Resampling speed on the reference case: a 1280x720x256 RGB volume
// (and the same in grey, one channel: .id volumes, grey cameras, every plane
// of a YUV input), an oblique plane, a 1280x720 output. bench/compare_vtk.sh runs VTK on the
// same data in the same run and prints the ratios.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "geometry/plane.h"
#include "sampling/resampler.h"
#include "volume.h"

namespace {

using namespace stfx;

constexpr int kW = 1280;
constexpr int kH = 720;
constexpr int kN = 256;

// The benchmark volume in one voxel order, built on first use only, so a
// filtered run does not pay for the others.
const Volume& volume_in(VoxelOrder order, int channels = 3) {
  static std::map<std::pair<VoxelOrder, int>, Volume> volumes;
  const auto key = std::make_pair(order, channels);
  auto found = volumes.find(key);
  if (found == volumes.end()) {
    found = volumes.emplace(key, bench::synthetic_volume(kW, kH, kN, channels, order)).first;
  }
  return found->second;
}

// The order `stfx render` loads its volume in for this interpolation.
const Volume& render_volume(Interpolation interpolation, int channels = 3) {
  return volume_in(fastest_voxel_order(interpolation, channels), channels);
}

// Must match bench/compare_vtk.sh's planes (the first is its --plane).
const Plane kOblique = plane_from_axes({-100.5, -50.5, 20}, {0.95, 0.05, 0.15}, {-0.04, 0.98, 0.1});
// Nearly perpendicular to t (slow motion: a frame change every 200 pixels).
const Plane kSlow = plane_from_axes({-20.5, -10.5, 100}, {0.97, 0.02, 0.005}, {-0.02, 0.99, 0.004});
// The x-t cross-section at row 360: output row j is time j * 256 / 720.
const Plane kCrossSection = plane_from_axes({-0.5, 359.5, -0.5}, {1, 0, 0}, {0, 0, 256.0 / 720.0});
const Plane* const kComparedPlanes[] = {&kOblique, &kSlow, &kCrossSection};

// A frame-parallel plane between two frames: the compute cost without the
// cache misses of jumping between frames.
const Plane kFlat = plane_from_axes({-0.5, -0.5, 20.5}, {1, 0, 0}, {0, 1, 0});

// The oblique plane's x and y steps with a tenth of its time steps: the same
// kernel and about as many pixels (814k against 787k inside the volume), with
// a tenth of the frame changes, so against BM_Resample it shows what the
// misses of jumping between frames cost.
const Plane kShallow = plane_from_axes({-100.5, -50.5, 20}, {0.95, 0.05, 0.015}, {-0.04, 0.98, 0.01});

void run_resample(benchmark::State& state, Interpolation interpolation, const Plane& plane, const VolumeView& view) {
  Image out;
  out.allocate({kW, kH, view.channels});
  SampleSettings settings;
  settings.interpolation = interpolation;
  settings.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    resample(view, plane, out, settings);
    benchmark::DoNotOptimize(out.pixels.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * kW * kH * view.channels);
  state.counters["ms_per_frame"] = benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3,
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// The oblique plane's instructions on a volume whose frames all alias one
// frame: what the kernel costs once the misses of frame jumps are gone. The
// aliased frames are not evenly spaced, so the AVX-512 linear kernel takes
// its frame-table path here (that of a wrapped ring); BM_ResampleShallow
// keeps the offline path.
void run_hot(benchmark::State& state, Interpolation interpolation, const Volume& volume) {
  VolumeView view = volume.view();
  const std::vector<const std::uint8_t*> aliases(static_cast<std::size_t>(view.depth), view.frames[0]);
  view.frames = aliases.data();
  run_resample(state, interpolation, kOblique, view);
}

// The kernels held to AVX2 while it lives, where the CPU has AVX-512.
struct Avx2Only {
  Avx2Only() { limit_kernels(KernelLimit::Avx2); }
  ~Avx2Only() { limit_kernels(KernelLimit::Best); }
  Avx2Only(const Avx2Only&) = delete;
  Avx2Only& operator=(const Avx2Only&) = delete;
};

void BM_Resample(benchmark::State& state, Interpolation interpolation) {
  run_resample(state, interpolation, kOblique, render_volume(interpolation).view());
}
void BM_ResampleGrey(benchmark::State& state, Interpolation interpolation) {
  run_resample(state, interpolation, kOblique, render_volume(interpolation, 1).view());
}
// Resamples `plane` from `view` into a 1280x720 image of `channels`, 2
// threads; run_compared: compare_vtk.sh's cases, plane (range 0:
// kComparedPlanes), channels (range 1).
void run_on_plane(benchmark::State& state, Interpolation interpolation, const Plane& plane, int channels,
                  const VolumeView& view) {
  Image out;
  out.allocate({kW, kH, channels});
  SampleSettings settings;
  settings.interpolation = interpolation;
  settings.threads = 2;
  for (auto _ : state) {
    resample(view, plane, out, settings);
    benchmark::DoNotOptimize(out.pixels.data());
  }
}
void run_compared(benchmark::State& state, Interpolation interpolation, const VolumeView& view) {
  run_on_plane(state, interpolation, *kComparedPlanes[state.range(0)], static_cast<int>(state.range(1)), view);
}
// In the order `stfx render` loads its volume for this plane (Rows for the
// x-t cross-section).
void BM_Compared(benchmark::State& state, Interpolation interpolation) {
  const auto channels = static_cast<int>(state.range(1));
  const Plane plane = *kComparedPlanes[state.range(0)];
  run_compared(state, interpolation,
               volume_in(fastest_voxel_order(interpolation, channels, std::span(&plane, 1)), channels).view());
}
// The same in each voxel order (range 2: 0 rows, 1 strips, 2 narrow strips),
// to show which order suits which plane.
void BM_ComparedOrder(benchmark::State& state, Interpolation interpolation) {
  const VoxelOrder orders[] = {VoxelOrder::Rows, VoxelOrder::Strips, VoxelOrder::NarrowStrips};
  run_compared(state, interpolation, volume_in(orders[state.range(2)], static_cast<int>(state.range(1))).view());
}
// Which voxel order suits how steep a plane is in t: the slow plane's x and
// y steps with t steps of range(0) thousandths of a frame a pixel (a frame
// change every 1000 / range(0) pixels), centred in the volume; channels
// range(1), order range(2) as BM_ComparedOrder. fastest_voxel_order's
// threshold between rows and strips comes from here.
void BM_OrderByTimeStep(benchmark::State& state, Interpolation interpolation) {
  const double dt = static_cast<double>(state.range(0)) / 1000.0;
  const Plane plane = plane_from_axes({-20.5, -10.5, 128.0 - dt * kW / 2}, {0.97, 0.02, dt}, {-0.02, 0.99, 0.004});
  const auto channels = static_cast<int>(state.range(1));
  const VoxelOrder orders[] = {VoxelOrder::Rows, VoxelOrder::Strips, VoxelOrder::NarrowStrips};
  run_on_plane(state, interpolation, plane, channels, volume_in(orders[state.range(2)], channels).view());
}
// The same under KernelLimit::Portable: the Highway kernels alone, where the
// hand-written x86 ones would run; with BM_ComparedOrder in the same run,
// the measure of whether a hand-written kernel still wins. Range 1 takes
// 1 to 4 channels here.
void BM_ComparedPortable(benchmark::State& state, Interpolation interpolation) {
  limit_kernels(KernelLimit::Portable);
  BM_ComparedOrder(state, interpolation);
  limit_kernels(KernelLimit::Best);
}
// The grey volume's frames through a frame table that is not evenly spaced
// (as a wrapped ring's): the portable kernels read taps lane by lane there.
void BM_ResampleGreyRing(benchmark::State& state, Interpolation interpolation) {
  VolumeView view = render_volume(interpolation, 1).view();
  std::vector<const std::uint8_t*> table(view.frames, view.frames + view.depth);
  std::swap(table[0], table[1]);  // one uneven step: no common pitch, same cost per tap
  view.frames = table.data();
  run_resample(state, interpolation, kOblique, view);
}
// The grey volume in each voxel order (range 1: 0 rows, 1 strips, 2 narrow strips).
void BM_ResampleGreyOrder(benchmark::State& state, Interpolation interpolation) {
  const VoxelOrder orders[] = {VoxelOrder::Rows, VoxelOrder::Strips, VoxelOrder::NarrowStrips};
  run_resample(state, interpolation, kOblique, volume_in(orders[state.range(1)], 1).view());
}
void BM_ResampleGreyHot(benchmark::State& state, Interpolation interpolation) {
  run_hot(state, interpolation, render_volume(interpolation, 1));
}
void BM_ResampleHot(benchmark::State& state, Interpolation interpolation) {
  run_hot(state, interpolation, render_volume(interpolation));
}
void BM_ResampleHotRows(benchmark::State& state, Interpolation interpolation) {
  run_hot(state, interpolation, volume_in(VoxelOrder::Rows));
}
// The other strip width than stfx render's choice, to show why it chooses.
void BM_ResampleOtherStrips(benchmark::State& state, Interpolation interpolation) {
  const VoxelOrder chosen = fastest_voxel_order(interpolation);
  const VoxelOrder other = chosen == VoxelOrder::Strips ? VoxelOrder::NarrowStrips : VoxelOrder::Strips;
  run_resample(state, interpolation, kOblique, volume_in(other).view());
}
void BM_ResampleRows(benchmark::State& state, Interpolation interpolation) {
  run_resample(state, interpolation, kOblique, volume_in(VoxelOrder::Rows).view());
}
void BM_ResampleAvx2(benchmark::State& state, Interpolation interpolation) {
  const Avx2Only avx2;
  BM_Resample(state, interpolation);
}
void BM_ResampleHotAvx2(benchmark::State& state, Interpolation interpolation) {
  const Avx2Only avx2;
  BM_ResampleHot(state, interpolation);
}
void BM_ResampleShallow(benchmark::State& state, Interpolation interpolation) {
  run_resample(state, interpolation, kShallow, render_volume(interpolation).view());
}
void BM_ResampleFlat(benchmark::State& state, Interpolation interpolation) {
  run_resample(state, interpolation, kFlat, render_volume(interpolation).view());
}
void BM_ResampleFlatAvx2(benchmark::State& state, Interpolation interpolation) {
  const Avx2Only avx2;
  BM_ResampleFlat(state, interpolation);
}

// The bandwidth bound: copying one output frame's worth of bytes.
void BM_MemcpyFrame(benchmark::State& state) {
  std::vector<std::uint8_t> src(static_cast<std::size_t>(kW) * kH * 3, 1);
  std::vector<std::uint8_t> dst(src.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), src.data(), src.size());
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(src.size()));
}

BENCHMARK_CAPTURE(BM_Resample, nearest, Interpolation::Nearest)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Resample, linear, Interpolation::Linear)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Resample, cubic, Interpolation::Cubic)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleGrey, nearest, Interpolation::Nearest)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleGrey, linear, Interpolation::Linear)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleGrey, cubic, Interpolation::Cubic)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Compared, nearest, Interpolation::Nearest)
    ->ArgsProduct({{0, 1, 2}, {3, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Compared, linear, Interpolation::Linear)
    ->ArgsProduct({{0, 1, 2}, {3, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Compared, cubic, Interpolation::Cubic)
    ->ArgsProduct({{0, 1, 2}, {3, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ComparedOrder, nearest, Interpolation::Nearest)
    ->ArgsProduct({{0, 1, 2}, {3, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ComparedOrder, linear, Interpolation::Linear)
    ->ArgsProduct({{0, 1, 2}, {3, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_OrderByTimeStep, nearest, Interpolation::Nearest)
    ->ArgsProduct({{5, 10, 20, 40, 80, 150}, {3, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_OrderByTimeStep, linear, Interpolation::Linear)
    ->ArgsProduct({{5, 10, 20, 40, 80, 150}, {3, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_OrderByTimeStep, cubic, Interpolation::Cubic)
    ->ArgsProduct({{5, 10, 20, 40, 80, 150}, {3, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ComparedOrder, cubic, Interpolation::Cubic)
    ->ArgsProduct({{0, 1, 2}, {3, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ComparedPortable, nearest, Interpolation::Nearest)
    ->ArgsProduct({{0, 1, 2}, {4, 3, 2, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ComparedPortable, linear, Interpolation::Linear)
    ->ArgsProduct({{0, 1, 2}, {4, 3, 2, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ComparedPortable, cubic, Interpolation::Cubic)
    ->ArgsProduct({{0, 1, 2}, {4, 3, 2, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleGreyRing, linear, Interpolation::Linear)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleGreyRing, cubic, Interpolation::Cubic)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleGreyOrder, linear, Interpolation::Linear)
    ->ArgsProduct({{2}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleGreyOrder, cubic, Interpolation::Cubic)
    ->ArgsProduct({{2}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleGreyHot, linear, Interpolation::Linear)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleRows, nearest, Interpolation::Nearest)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleRows, linear, Interpolation::Linear)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleRows, cubic, Interpolation::Cubic)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleOtherStrips, linear, Interpolation::Linear)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleOtherStrips, cubic, Interpolation::Cubic)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleAvx2, linear, Interpolation::Linear)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleHotAvx2, linear, Interpolation::Linear)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleShallow, linear, Interpolation::Linear)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleFlat, linear, Interpolation::Linear)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleFlatAvx2, linear, Interpolation::Linear)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleHot, nearest, Interpolation::Nearest)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleHot, linear, Interpolation::Linear)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ResampleHotRows, linear, Interpolation::Linear)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_MemcpyFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

// The run's header names the SIMD the CPU has and the kernels use, so that
// numbers from different machines can be told apart.
// STFX_KERNELS=avx2 holds every kernel to AVX2 (the hand-written ones and
// the portable ones), to measure what an AVX2-only CPU gets on an AVX-512
// one; STFX_KERNELS=portable runs the portable kernels alone (what an arm
// CPU runs, here on this CPU's best target).
int main(int argc, char** argv) {
  const char* limit = std::getenv("STFX_KERNELS");
  if (limit != nullptr && !limit_kernels_by_name(limit)) {
    std::fprintf(stderr, "resample_bench: STFX_KERNELS: unknown value '%s' (portable or avx2)\n", limit);
    return 2;
  }
  benchmark::AddCustomContext("cpu_simd_flags", bench::cpu_simd_flags());
  benchmark::AddCustomContext("portable_kernels", portable_kernel_target());
  benchmark::AddCustomContext("avx512_kernels", avx512_kernels_run() ? "yes" : "no");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
