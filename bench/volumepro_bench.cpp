// The VolumePro-style board model against the software ray caster, side by
// side: a 512x512 view of a 256^3 grey volume (bench/view_bench.cpp's
// textured ball, the camera of vtk_raycast.py: azimuth 30, elevation 20,
// orthographic), composite and MIP, on 2 threads (argument: threads).
//   - BM_Software/*: SoftwareVolumeViewer::render (brick map built once).
//   - BM_Board/*: the volumepro renderer's render_view on a loaded board
//     (classified and encoded once, as for any further view of the same
//     frames).
//   - BM_Rolling/*: the live case, one new frame then a view: software
//     rebuilds its brick map for the new frame; the board updates one slice
//     and re-encodes only it.
// Before the benchmarks it prints the PSNR of the board's images against the
// caster's (the "matched quality"). Times are wall clock (real) and the CPU
// time of the whole process (all threads): on a shared, loaded machine the
// CPU time over the thread count estimates the wall time the same work takes
// on that many idle cores. bench/volumepro_compare.sh runs it with
// --benchmark_repetitions=5 and prints the ratios of the medians.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <vector>

#include "core/memory_budget.h"
#include "software/ray_caster.h"
#include "software/software_renderer.h"
#include "volumepro/volumepro_renderer.h"

namespace {

constexpr int kSide = 256;

std::vector<std::uint8_t> ball_frame(int t) {
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(kSide) * kSide);
  std::size_t k = 0;
  for (int y = 0; y < kSide; ++y) {
    for (int x = 0; x < kSide; ++x) {
      const int r2 = (2 * x - 255) * (2 * x - 255) + (2 * y - 255) * (2 * y - 255) + (2 * t - 255) * (2 * t - 255);
      frame[k++] = static_cast<std::uint8_t>(r2 < 240 * 240 ? 64 + (r2 / 256 + x + 2 * y + 3 * t) % 192 : 0);
    }
  }
  return frame;
}

stfx::Volume ball_volume() {
  stfx::MemoryBudget budget = stfx::MemoryBudget::from_physical_ram(0.9);
  stfx::Volume volume = std::move(stfx::Volume::create({kSide, kSide, 1}, kSide, budget, "bench").value());
  for (int t = 0; t < kSide; ++t) volume.push(ball_frame(t).data());
  return volume;
}

const stfx::Volume& bench_volume() {
  static const stfx::Volume volume = ball_volume();
  return volume;
}

stfx::ViewSettings settings_for(stfx::ViewMode mode, int threads) {
  stfx::ViewSettings settings;
  settings.mode = mode;
  settings.camera = {30, 20, 1, false};
  settings.width = 512;
  settings.height = 512;
  settings.step = 1;
  settings.threads = threads;
  return settings;
}

std::unique_ptr<stfx::Renderer> loaded(std::unique_ptr<stfx::Renderer> renderer) {
  const stfx::Volume& volume = bench_volume();
  if (!renderer->allocate(volume.layout(), kSide)) return nullptr;
  for (int t = 0; t < kSide; ++t) {
    if (!renderer->push(volume.frame_at(static_cast<std::size_t>(t)))) return nullptr;
  }
  return renderer;
}

void BM_Software(benchmark::State& state, stfx::ViewMode mode) {
  const stfx::SoftwareVolumeViewer viewer(bench_volume().view(), 2);
  const stfx::ViewSettings settings = settings_for(mode, static_cast<int>(state.range(0)));
  stfx::Image out;
  for (auto _ : state) {
    auto rendered = viewer.render(settings, out);
    if (!rendered) state.SkipWithError(rendered.error().message.c_str());
    benchmark::DoNotOptimize(out.pixels.data());
  }
}

void BM_Board(benchmark::State& state, stfx::ViewMode mode) {
  auto board = loaded(stfx::make_volumepro_renderer());
  if (!board) {
    state.SkipWithError("loading the board failed");
    return;
  }
  const stfx::ViewSettings settings = settings_for(mode, static_cast<int>(state.range(0)));
  stfx::Image out;
  if (!board->render_view(settings, out)) state.SkipWithError("render_view failed");  // classify + encode once
  for (auto _ : state) {
    auto rendered = board->render_view(settings, out);
    if (!rendered) state.SkipWithError(rendered.error().message.c_str());
    benchmark::DoNotOptimize(out.pixels.data());
  }
}

// One new frame, then a view (the renderers' own rolling volumes).
void BM_Rolling(benchmark::State& state, stfx::ViewMode mode, bool board) {
  auto renderer = loaded(board ? stfx::make_volumepro_renderer() : stfx::make_software_renderer());
  if (!renderer) {
    state.SkipWithError("loading failed");
    return;
  }
  const stfx::ViewSettings settings = settings_for(mode, static_cast<int>(state.range(0)));
  stfx::Image out;
  if (!renderer->render_view(settings, out)) state.SkipWithError("render_view failed");
  // The frame that leaves the ring comes back as the newest: every push
  // updates a slice (the volume turns over in t, a ball rolling through
  // time) while the work per view stays that of the same volume.
  const stfx::Volume& volume = bench_volume();
  std::size_t k = 0;
  for (auto _ : state) {
    if (!renderer->push(volume.frame_at(k++ % volume.size()))) state.SkipWithError("push failed");
    auto rendered = renderer->render_view(settings, out);
    if (!rendered) state.SkipWithError(rendered.error().message.c_str());
    benchmark::DoNotOptimize(out.pixels.data());
  }
}

double psnr(const stfx::Image& a, const stfx::Image& b) {
  double sum = 0;
  for (std::size_t k = 0; k < a.pixels.size(); ++k) {
    const double d = static_cast<double>(a.pixels[k]) - b.pixels[k];
    sum += d * d;
  }
  const double mse = sum / static_cast<double>(a.pixels.size());
  return mse == 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
}

void print_quality() {
  const stfx::SoftwareVolumeViewer viewer(bench_volume().view(), 2);
  auto board = loaded(stfx::make_volumepro_renderer());
  for (stfx::ViewMode mode : {stfx::ViewMode::Composite, stfx::ViewMode::Mip}) {
    const stfx::ViewSettings settings = settings_for(mode, 2);
    stfx::Image reference;
    stfx::Image image;
    if (!board || !viewer.render(settings, reference) || !board->render_view(settings, image)) {
      std::printf("quality: rendering failed\n");
      return;
    }
    std::printf("quality: %s 256^3 -> 512x512, volumepro vs software ray caster: PSNR %.1f dB\n", stfx::to_string(mode),
                psnr(image, reference));
  }
}

BENCHMARK_CAPTURE(BM_Software, composite, stfx::ViewMode::Composite)
    ->Arg(2)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Board, composite, stfx::ViewMode::Composite)
    ->Arg(2)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Software, mip, stfx::ViewMode::Mip)
    ->Arg(2)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Board, mip, stfx::ViewMode::Mip)
    ->Arg(2)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Rolling, software_composite, stfx::ViewMode::Composite, false)
    ->Arg(2)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Rolling, board_composite, stfx::ViewMode::Composite, true)
    ->Arg(2)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Rolling, software_mip, stfx::ViewMode::Mip, false)
    ->Arg(2)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Rolling, board_mip, stfx::ViewMode::Mip, true)
    ->Arg(2)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  print_quality();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
