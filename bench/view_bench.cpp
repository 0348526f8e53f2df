// Volume view speed: a 512x512 view of a 256^3 grey volume, composite and
// MIP, 2 threads (bench/compare_view_vtk.sh runs it against VTK's
// vtkFixedPointVolumeRayCastMapper in scripts/reference/vtk_raycast.py).
//
// The volume (the same formula as vtk_raycast.py, in integers so both sides
// build identical data): r2 = (2x-255)^2 + (2y-255)^2 + (2t-255)^2;
// value = r2 < 240^2 ? 64 + (r2 / 256 + x + 2y + 3t) % 192 : 0
// (a ball of radius 120 voxels with texture, empty around it).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/memory_budget.h"
#include "sampling/resampler.h"
#include "software/ray_caster.h"
#include "volume.h"

namespace {

constexpr int kSide = 256;

stfx::Volume ball_volume() {
  stfx::MemoryBudget budget = stfx::MemoryBudget::from_physical_ram(0.9);
  stfx::Volume volume = std::move(stfx::Volume::create({kSide, kSide, 1}, kSide, budget, "view bench").value());
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(kSide) * kSide);
  for (int t = 0; t < kSide; ++t) {
    std::size_t k = 0;
    for (int y = 0; y < kSide; ++y) {
      for (int x = 0; x < kSide; ++x) {
        const int r2 = (2 * x - 255) * (2 * x - 255) + (2 * y - 255) * (2 * y - 255) + (2 * t - 255) * (2 * t - 255);
        frame[k++] = static_cast<std::uint8_t>(r2 < 240 * 240 ? 64 + (r2 / 256 + x + 2 * y + 3 * t) % 192 : 0);
      }
    }
    volume.push(frame.data());
  }
  return volume;
}

const stfx::Volume& bench_volume() {
  static const stfx::Volume volume = ball_volume();
  return volume;
}

// The camera of vtk_raycast.py: azimuth 30, elevation 20, orthographic, the
// 256^2 x-y extent filling the 512^2 view; 1 voxel steps.
void BM_View(benchmark::State& state, stfx::ViewMode mode) {
  const stfx::SoftwareVolumeViewer viewer(bench_volume().view(), 2);
  stfx::ViewSettings settings;
  settings.mode = mode;
  settings.camera = {30, 20, 1, false};
  settings.width = 512;
  settings.height = 512;
  settings.step = 1;
  settings.threads = static_cast<int>(state.range(0));
  stfx::Image out;
  for (auto _ : state) {
    auto rendered = viewer.render(settings, out);
    if (!rendered) state.SkipWithError(rendered.error().message.c_str());
    benchmark::DoNotOptimize(out.pixels.data());
  }
}

void BM_BrickMap(benchmark::State& state) {
  for (auto _ : state) {
    const stfx::BrickMap bricks(bench_volume().view(), 2);
    benchmark::DoNotOptimize(bricks.size());
  }
}

BENCHMARK_CAPTURE(BM_View, composite, stfx::ViewMode::Composite)
    ->Arg(2)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_View, mip, stfx::ViewMode::Mip)->Arg(2)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BrickMap)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

// The run's header names the CPU's SIMD and the march's Highway target.
// STFX_KERNELS=avx2 holds the march to Highway's AVX2 target (what an
// AVX2-only CPU runs); STFX_KERNEL_TARGET=NAME pins any target of
// stfx::portable_kernel_targets() (e.g. SSE4, EMU128).
int main(int argc, char** argv) {
  const char* limit = std::getenv("STFX_KERNELS");
  const char* target = std::getenv("STFX_KERNEL_TARGET");
  if (limit != nullptr && !stfx::limit_kernels_by_name(limit)) {
    std::fprintf(stderr, "view_bench: STFX_KERNELS: unknown value '%s' (portable or avx2)\n", limit);
    return 2;
  }
  if (target != nullptr) stfx::use_portable_kernel_target(target);
  benchmark::AddCustomContext("cpu_simd_flags", stfx::bench::cpu_simd_flags());
  benchmark::AddCustomContext("march_target", stfx::portable_kernel_target());
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
