// The live runtime's per-frame costs on the case: 1280x720 RGB, a
// 240-frame rolling buffer, 1 and 2 threads. Per output frame: the time map
// and Liquid Time (target >= 300 fps), animated planes (>= 100 fps), the
// elastic screen (a surface refilled every frame), ingest of one frame (<= 1
// ms), the tracker; and a memcpy of one frame, the bound.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "control/config.h"
#include "core/memory_budget.h"
#include "live/liquid_time.h"
#include "live/plane_effect.h"
#include "live/surface_effect.h"
#include "live/time_map.h"
#include "presence/tracker.h"
#include "sampling/resampler.h"
#include "software/software_renderer.h"
#include "sources.h"

namespace {

using namespace stfx;

constexpr int kW = 1280;
constexpr int kH = 720;
constexpr int kFrames = 240;

Frame pattern_frame(int t) {
  Frame frame;
  frame.allocate({kW, kH, ColourModel::Rgb});
  std::uint8_t* p = frame.planes[0].pixels.data();
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x, p += 3) {
      p[0] = static_cast<std::uint8_t>(x * 3 + t * 7);
      p[1] = static_cast<std::uint8_t>(y * 5 + t);
      p[2] = static_cast<std::uint8_t>((x ^ y) + t * 3);
    }
  }
  return frame;
}

const FrameFormat kFormat{kW, kH, ColourModel::Rgb};

// The rolling buffer as a piece has it: held by the software renderer.
SoftwareRenderer& shared_buffer() {
  static SoftwareRenderer buffer = [] {
    SoftwareRenderer b;
    (void)b.allocate(kFormat.plane(0), kFrames);
    for (int t = 0; t < kFrames; ++t) (void)b.push(pattern_frame(t).planes[0].pixels.data());
    return b;
  }();
  return buffer;
}

void run_effect(benchmark::State& state, Effect& effect) {
  SoftwareRenderer& buffer = shared_buffer();
  Frame out;
  out.allocate(kFormat);
  PresenceSnapshot presence;
  presence.add({0.3f, 0.5f, 1.0f, 1});
  presence.add({0.7f, 0.4f, 1.0f, 2});
  const RenderContext ctx{buffer, 1.0, 1.0 / 30.0, presence, static_cast<int>(state.range(0))};
  for (auto _ : state) {
    (void)effect.render(ctx, out);
    benchmark::DoNotOptimize(out.planes[0].pixels.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * kW * kH * 3);
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// The worst case: every row crosses the whole 240-frame depth.
void BM_TimeMapRadialFullDepth(benchmark::State& state) {
  TimeMapConfig config;
  config.generator = MapGenerator::Radial;
  auto effect = TimeMapEffect::create(config, nullptr, kW, kH, kFrames).value();
  run_effect(state, *effect);
}

// The same with the delay sampler's portable kernels pinned to the weakest
// target this CPU has (Highway's scalar one on x86: the scalar blend, no
// vectors), in the same run: what the vector blend gains.
void on_weakest_target(benchmark::State& state, void (*bench)(benchmark::State&)) {
  const std::vector<std::string> targets = portable_kernel_targets();
  use_portable_kernel_target(targets.back());
  state.SetLabel(targets.back());
  bench(state);
  use_portable_kernel_target("");
}
void BM_TimeMapRadialFullDepthWeakest(benchmark::State& state) {
  on_weakest_target(state, BM_TimeMapRadialFullDepth);
}

// A gentler map: a horizontal ramp over 30 frames (a second at 30 fps).
void BM_TimeMapRamp30(benchmark::State& state) {
  TimeMapConfig config;
  config.generator = MapGenerator::Horizontal;
  config.depth = 30;
  auto effect = TimeMapEffect::create(config, nullptr, kW, kH, kFrames).value();
  run_effect(state, *effect);
}

// Two visitors, the shipped piece's parameters, the field settled.
void BM_LiquidTime(benchmark::State& state) {
  LiquidConfig config;
  config.depth = 80;
  config.radius = 0.16;
  config.attack = 0.0;
  auto effect = LiquidTimeEffect::create(config, kW, kH, kFrames).value();
  run_effect(state, *effect);
}

void BM_LiquidTimeWeakest(benchmark::State& state) {
  on_weakest_target(state, BM_LiquidTime);
}

void BM_AnimatedPlanes(benchmark::State& state) {
  PlanesConfig config;
  config.mode = PlaneMode::Interpolate;
  config.front.tilt_x = 120;
  config.back.age = 200;
  config.back.tilt_y = -60;
  config.slices = 90;
  auto effect = PlaneEffect::create(config, Interpolation::Linear, kW, kH, kFrames).value();
  double* tilt = effect->param("front.tilt_x");
  SoftwareRenderer& buffer = shared_buffer();
  Frame out;
  out.allocate(kFormat);
  PresenceSnapshot presence;
  const RenderContext ctx{buffer, 1.0, 1.0 / 30.0, presence, static_cast<int>(state.range(0))};
  double t = 0.0;
  for (auto _ : state) {
    *tilt = 120.0 * (0.5 + 0.5 * std::sin(t));  // a keyframed parameter changes every frame
    t += 0.05;
    (void)effect->render(ctx, out);
    benchmark::DoNotOptimize(out.planes[0].pixels.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * kW * kH * 3);
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// The elastic screen (config/elastic-screen.toml's surface, at the buffer's
// size): a bicubic NURBS net of 6 x 4 control points over the frame, two
// visitors walking, so the control points move and the grid is refilled
// every frame; then it is sampled. Arg 1: rational weights.
void BM_ElasticScreen(benchmark::State& state) {
  Surface net;
  net.kind = SurfaceKind::Nurbs;
  SplineSurface& sp = net.spline;
  sp.columns = 6;
  sp.rows = 4;
  for (int b = 0; b < sp.rows; ++b) {
    for (int a = 0; a < sp.columns; ++a) {
      sp.points.emplace_back(-0.5 + kW * a / 5.0, -0.5 + kH * b / 3.0, 5.0);
      if (state.range(1) != 0) sp.weights.push_back(0.8 + 0.1 * ((a + b) % 3));
    }
  }
  sp.knots_u = clamped_uniform_knots(sp.columns, 3);
  sp.knots_v = clamped_uniform_knots(sp.rows, 3);
  SurfaceFile file;
  file.surfaces = {net};
  file.between = Between::Explicit;
  SurfaceEffectConfig config;
  config.presence = true;
  config.depth = 60;
  config.attack = 0.1;
  auto effect = SurfaceEffect::create(config, file, Interpolation::Linear, kW, kH, kFrames).value();
  SoftwareRenderer& buffer = shared_buffer();
  Frame out;
  out.allocate(kFormat);
  PresenceSnapshot presence;
  double t = 0.0;
  const long long refills = effect->refills();
  for (auto _ : state) {
    t += 0.05;
    presence.clear();
    presence.add({static_cast<float>(0.5 + 0.3 * std::sin(t)), 0.5f, 1.0f, 1});
    presence.add({0.3f, static_cast<float>(0.5 + 0.2 * std::cos(t)), 1.0f, 2});
    const RenderContext ctx{buffer, 1.0, 1.0 / 30.0, presence, static_cast<int>(state.range(0))};
    (void)effect->render(ctx, out);
    benchmark::DoNotOptimize(out.planes[0].pixels.data());
  }
  state.counters["refills_per_frame"] = static_cast<double>(effect->refills() - refills) /
                                        static_cast<double>(std::max<std::int64_t>(1, state.iterations()));
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Ingest(benchmark::State& state) {
  SoftwareRenderer& buffer = shared_buffer();
  const Frame frame = pattern_frame(3);
  for (auto _ : state) (void)buffer.push(frame.planes[0].pixels.data());
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * kW * kH * 3);
}

void BM_Tracker(benchmark::State& state) {
  TrackerConfig config;
  auto tracker = make_tracker_presence(config).value();
  std::vector<Frame> frames;
  for (int t = 0; t < 8; ++t) frames.push_back(pattern_frame(t * 5));
  PresenceSnapshot snapshot;
  std::size_t k = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    tracker->on_frame(frames[k++ % frames.size()], seconds);
    tracker->current(seconds, snapshot);
    seconds += 1.0 / 30.0;
  }
}

// The embedded default sources, 640x360 on one core (a live piece needs 30 fps).
void BM_VirtualSource(benchmark::State& state, const char* spec) {
  auto source = std::move(open_source(spec).value());
  Frame frame;
  frame.allocate(source->info().format);
  double timestamp = 0.0;
  for (auto _ : state) {
    if (!source->next(frame, timestamp)) state.SkipWithError("the source failed");
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_VirtualSource, shapes, "virtual:shapes")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_VirtualSource, walker, "virtual:walker")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_VirtualSource, noise, "virtual:noise")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MemcpyFrame(benchmark::State& state) {
  std::vector<std::uint8_t> a(static_cast<std::size_t>(kW) * kH * 3, 1);
  std::vector<std::uint8_t> b(a.size());
  for (auto _ : state) {
    std::memcpy(b.data(), a.data(), a.size());
    benchmark::DoNotOptimize(b.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(a.size()));
}

BENCHMARK(BM_TimeMapRadialFullDepth)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TimeMapRadialFullDepthWeakest)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TimeMapRamp30)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LiquidTime)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LiquidTimeWeakest)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_AnimatedPlanes)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ElasticScreen)->Args({1, 0})->Args({2, 0})->Args({2, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Ingest)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Tracker)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MemcpyFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
