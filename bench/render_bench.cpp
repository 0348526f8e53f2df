// The per-frame cost of `stfx render` beside its sampling alone: the render
// loop's own code (FrameSampler on the software renderer, then the output's writer) on a 1280x720x64
// volume, 2 threads, the bench's oblique plane, for an RGB input written as
// .y4m (sampling, RGB -> YUV 4:2:0, writing) and a grey input written as
// .raw (sampling, writing), each against the same sampling without output.
// The files go to a folder in /dev/shm (else /tmp), removed at the end.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "geometry/plane.h"
#include "io/format.h"
#include "sampling/colour.h"
#include "sampling/frame_sampler.h"
#include "sampling/resampler.h"
#include "software/software_renderer.h"
#include "volume.h"

namespace {

using namespace stfx;

constexpr int kW = 1280;
constexpr int kH = 720;
constexpr int kN = 64;

const Plane kOblique = plane_from_axes({-100.5, -50.5, 5}, {0.95, 0.05, 0.04}, {-0.04, 0.98, 0.03});

// The input volume, held by the software renderer as `stfx render` has it.
Renderer& volume_of(ColourModel model) {
  static std::unique_ptr<SoftwareRenderer> held[2];
  const int k = model == ColourModel::Rgb ? 0 : 1;
  if (!held[k]) {
    held[k] = std::make_unique<SoftwareRenderer>();
    const int channels = model == ColourModel::Rgb ? 3 : 1;
    (void)held[k]->adopt(
        bench::synthetic_volume(kW, kH, kN, channels, fastest_voxel_order(Interpolation::Linear, channels)));
  }
  return *held[k];
}

std::filesystem::path scratch_folder() {
  const std::filesystem::path base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp";
  return base / ("stfx-render-bench-" + std::to_string(getpid()));
}

// Renders into `extension` output (empty: sampling alone, no output).
void run_render(benchmark::State& state, ColourModel input, ColourModel output, const std::string& extension) {
  const FrameFormat format{kW, kH, output};
  FrameSampler sampler({&volume_of(input)}, FrameFormat{kW, kH, input}, format, Interpolation::Linear, 0, 2);
  Frame frame;
  frame.allocate(format);
  const std::filesystem::path folder = scratch_folder();
  std::filesystem::create_directories(folder);
  std::unique_ptr<FrameWriter> writer;
  if (!extension.empty()) {
    OutputOptions options;
    options.force = true;
    auto opened = open_writer((folder / ("out" + extension)).string(), format, options);
    if (!opened) {
      state.SkipWithError(opened.error().message.c_str());
      return;
    }
    writer = std::move(opened.value());
  }
  for (auto _ : state) {
    (void)sampler.sample(kOblique, frame);
    if (writer) {
      auto written = writer->write(frame);
      if (!written) state.SkipWithError(written.error().message.c_str());
    }
    benchmark::DoNotOptimize(frame.planes[0].pixels.data());
  }
  if (writer) (void)writer->finish();
  std::filesystem::remove_all(folder);
  state.counters["ms_per_frame"] = benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3,
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_RgbSampleOnly(benchmark::State& state) {
  run_render(state, ColourModel::Rgb, ColourModel::Rgb, "");
}
void BM_RgbToY4m(benchmark::State& state) {
  run_render(state, ColourModel::Rgb, ColourModel::Yuv420, ".y4m");
}
void BM_GreySampleOnly(benchmark::State& state) {
  run_render(state, ColourModel::Grey, ColourModel::Grey, "");
}
void BM_GreyToRaw(benchmark::State& state) {
  run_render(state, ColourModel::Grey, ColourModel::Grey, ".raw");
}

// The conversion alone (RGB -> YUV 4:2:0), as the y4m path does it.
void BM_RgbToYuvConversion(benchmark::State& state) {
  Frame rgb;
  rgb.allocate({kW, kH, ColourModel::Rgb});
  for (std::size_t k = 0; k < rgb.planes[0].pixels.size(); ++k)
    rgb.planes[0].pixels[k] = static_cast<std::uint8_t>(k * 7);
  Frame yuv;
  yuv.allocate({kW, kH, ColourModel::Yuv420});
  for (auto _ : state) {
    convert_frame(rgb, yuv, static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(yuv.planes[0].pixels.data());
  }
}

BENCHMARK(BM_RgbToYuvConversion)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RgbSampleOnly)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RgbToY4m)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GreySampleOnly)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GreyToRaw)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::AddCustomContext("cpu_simd_flags", bench::cpu_simd_flags());
  benchmark::AddCustomContext("portable_kernels", portable_kernel_target());
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
