// Surfaces against planes (issue 17's case): 1280x720 from 1280x720x256, 2
// threads, linear. BM_SurfacePlane samples the oblique plane of
// compare_vtk.sh; BM_SurfaceNurbs a bicubic NURBS surface over the same
// region, bent in t around it (its grid of points filled once, as a render
// fills it once per frame); BM_SurfaceFill the filling itself (what a live
// surface whose control points move costs each frame). bench/
// compare_surface_vtk.sh runs VTK's vtkProbeFilter on the same points
// (--write-points) and prints the ratio.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "geometry/spline_rows.h"
#include "geometry/surface_grid.h"
#include "sampling/surface_resampler.h"
#include "volume.h"

namespace stfx {
namespace {

constexpr int kW = 1280;
constexpr int kH = 720;
constexpr int kD = 256;
const VolumeExtent kExtent{kW, kH, kD};
const Plane kOblique = plane_from_axes({-100.5, -50.5, 20}, {0.95, 0.05, 0.15}, {-0.04, 0.98, 0.1});

const Volume& volume(int channels) {
  static const Volume rgb = bench::synthetic_volume(kW, kH, kD, 3, fastest_voxel_order(Interpolation::Linear, 3));
  static const Volume grey = bench::synthetic_volume(kW, kH, kD, 1, fastest_voxel_order(Interpolation::Linear, 1));
  return channels == 1 ? grey : rgb;
}

// A 7 x 5 bicubic net on the oblique plane's points, bumped +-12 frames in t.
Surface nurbs_surface(double phase = 0.0) {
  Surface s;
  s.kind = SurfaceKind::Nurbs;
  SplineSurface& sp = s.spline;
  sp.columns = 7;
  sp.rows = 5;
  sp.degree_u = 3;
  sp.degree_v = 3;
  for (int b = 0; b < sp.rows; ++b) {
    for (int a = 0; a < sp.columns; ++a) {
      const double u = static_cast<double>(a) / (sp.columns - 1);
      const double v = static_cast<double>(b) / (sp.rows - 1);
      glm::dvec3 p = kOblique.origin + u * kW * kOblique.u + v * kH * kOblique.v;
      p.z += 12.0 * std::sin(3.0 * a + 2.0 * b + phase);
      sp.points.push_back(p);
    }
  }
  sp.knots_u = clamped_uniform_knots(sp.columns, 3);
  sp.knots_v = clamped_uniform_knots(sp.rows, 3);
  return s;
}

SurfacePath nurbs_path() {
  return std::move(SurfacePath::create({nurbs_surface()}, Between::Explicit, 0, kExtent).value());
}

void BM_SurfacePlane(benchmark::State& state) {
  const auto channels = static_cast<int>(state.range(0));
  Image out;
  out.allocate({kW, kH, channels});
  SampleSettings settings;
  settings.threads = 2;
  const VolumeView view = volume(channels).view();
  for (auto _ : state) {
    resample(view, kOblique, out, settings);
    benchmark::DoNotOptimize(out.pixels.data());
  }
}

// Points of `surface` sampled, their grid filled once; range 0 the channels.
void run_points(benchmark::State& state, const Surface& surface) {
  const auto channels = static_cast<int>(state.range(0));
  SurfacePath path = std::move(SurfacePath::create({surface}, Between::Explicit, 0, kExtent).value());
  SurfaceGrid grid;
  grid.allocate(kW, kH);
  SurfacePath::FillOptions options;
  options.threads = 2;
  (void)path.fill(0, options, grid);
  Image out;
  out.allocate({kW, kH, channels});
  SampleSettings settings;
  settings.threads = 2;
  const VolumeView view = volume(channels).view();
  for (auto _ : state) {
    (void)resample_points(view, grid, out, settings);
    benchmark::DoNotOptimize(out.pixels.data());
  }
}

void BM_SurfaceNurbs(benchmark::State& state) {
  run_points(state, nurbs_surface());
}
// The oblique plane as points (the grid, not the plane kernels): what the
// points kernels cost beside the plane kernels on the same samples.
void BM_SurfacePlanePoints(benchmark::State& state) {
  run_points(state, surface_of_plane(kOblique));
}

// Control points that move every frame: the surface changes, the grid is
// filled again (the spline's bases stay: they depend on the knots only).
// Arg 0: polynomial (weights all 1), 1: rational (weights 0.5 .. 1.5).
// Range 1: threads.
void BM_SurfaceFill(benchmark::State& state) {
  const bool rational = state.range(0) != 0;
  Surface start = nurbs_surface();
  if (rational) {
    for (std::size_t k = 0; k < start.spline.points.size(); ++k) {
      start.spline.weights.push_back(1.0 + 0.5 * std::sin(1.7 * static_cast<double>(k)));
    }
  }
  SurfacePath path = std::move(SurfacePath::create({start}, Between::Explicit, 0, kExtent).value());
  SurfaceGrid grid;
  grid.allocate(kW, kH);
  SurfacePath::FillOptions options;
  options.threads = static_cast<int>(state.range(1));
  (void)path.fill(0, options, grid);
  Surface& key = path.mutable_keys()[0];  // the live effect's move, by hand
  std::vector<glm::dvec3> moved = key.spline.points;
  double phase = 0.0;
  for (auto _ : state) {
    phase += 0.1;
    for (std::size_t k = 0; k < moved.size(); ++k)
      moved[k].z = start.spline.points[k].z + 3.0 * std::sin(phase + static_cast<double>(k));
    key.spline.points = moved;
    (void)path.fill(0, options, grid);
    benchmark::DoNotOptimize(grid.t.data());
  }
}
BENCHMARK(BM_SurfacePlane)->Arg(3)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SurfaceNurbs)->Arg(3)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SurfacePlanePoints)->Arg(3)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SurfaceFill)->Args({0, 2})->Args({1, 2})->Args({0, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

// The NURBS surface's points, as float64 x, y, t per pixel (row-major), for
// the VTK side.
int write_points(const char* path) {
  SurfacePath surfaces = nurbs_path();
  SurfaceGrid grid;
  grid.allocate(kW, kH);
  SurfacePath::FillOptions options;
  (void)surfaces.fill(0, options, grid);
  std::ofstream out(path, std::ios::binary);
  for (std::size_t k = 0; k < grid.x.size(); ++k) {
    const double p[3] = {grid.x[k] / kGridOne, grid.y[k] / kGridOne, grid.t[k] / kGridOne};
    out.write(reinterpret_cast<const char*>(p), sizeof p);
  }
  return out ? 0 : 1;
}

// The NURBS surface sampled (RGB, linear), for comparing with VTK's bytes.
int write_image(const char* path) {
  SurfacePath surfaces = nurbs_path();
  SurfaceGrid grid;
  grid.allocate(kW, kH);
  (void)surfaces.fill(0, {}, grid);
  Image out;
  out.allocate({kW, kH, 3});
  SampleSettings settings;
  settings.threads = 2;
  (void)resample_points(volume(3).view(), grid, out, settings);
  std::ofstream file(path, std::ios::binary);
  file.write(reinterpret_cast<const char*>(out.pixels.data()), static_cast<std::streamsize>(out.pixels.size()));
  return file ? 0 : 1;
}

}  // namespace
}  // namespace stfx

// STFX_KERNELS=avx2 or portable as in resample_bench: what an AVX2-only or
// an arm CPU runs, measured here.
int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--write-points") == 0) return stfx::write_points(argv[2]);
  if (argc == 3 && std::strcmp(argv[1], "--write-image") == 0) return stfx::write_image(argv[2]);
  const char* limit = std::getenv("STFX_KERNELS");
  if (limit != nullptr && !stfx::limit_kernels_by_name(limit)) {
    std::fprintf(stderr, "surface_bench: STFX_KERNELS: unknown value '%s' (portable or avx2)\n", limit);
    return 2;
  }
  benchmark::AddCustomContext("cpu_simd_flags", stfx::bench::cpu_simd_flags());
  benchmark::AddCustomContext("portable_kernels", stfx::portable_kernel_target());
  benchmark::AddCustomContext("spline_rows", stfx::spline_rows::fill_run_target());
  benchmark::AddCustomContext("avx512_kernels", stfx::avx512_kernels_run() ? "yes" : "no");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
