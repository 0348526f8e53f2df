// A bezier's or NURBS's grid row straight into the 16.16 grid
// (surface_grid.h), in portable SIMD (Google Highway, spline_rows_hwy.cpp):
// the live surface effect refills a whole 720p grid whenever its control
// points move, so this is its per-frame cost.
//
// Each run of pixels shares one knot span: pixel i's point is the sum over
// k = 0..degree of basis[k * width + i] times the run's curve points c[k]
// (x, y, z and, rational, the weights w), times the inverse of the weight
// sum when rational (one division a pixel, not three), then mapped and
// rounded in one step, floor(p grid_scale + grid_shift) (the map p scale +
// shift and floor(65536 p + 0.5) folded together); where the mapped point
// is outside the grid's limit the pixel is background (x = kNoPoint, y = t
// = 0). Against evaluating the surface and rounding it (SurfacePath's
// other paths) a grid number can differ by one unit (1/65536 voxel) where
// the folded rounding falls the other side of a half.
// outside the grid's limit the pixel is background (x = kNoPoint, y = t = 0).
// Every target computes each lane with the scalar order of operations and no
// fused multiply-adds, so all give the same grid.
#pragma once

#include <cstdint>

namespace stfx::spline_rows {

inline constexpr double kGridUnits = 65536.0;  // geometry/surface_grid.h's kGridOne

struct Run {
  const double* basis = nullptr;  // (degree + 1) rows of `width`
  int width = 0;
  const double* cx = nullptr;  // the run's curve points from its first column
  const double* cy = nullptr;
  const double* cz = nullptr;
  const double* cw = nullptr;   // rational only
  double scale[3] = {1, 1, 1};  // the map: p scale + shift, in voxels
  double shift[3] = {0, 0, 0};
  // The map and the rounding in one: floor(p grid_scale + grid_shift) is
  // the grid's number (set_map() fills them).
  double grid_scale[3] = {kGridUnits, kGridUnits, kGridUnits};
  double grid_shift[3] = {0.5, 0.5, 0.5};

  void set_map(const double (&map_scale)[3], const double (&map_shift)[3]) {
    for (int a = 0; a < 3; ++a) {
      scale[a] = map_scale[a];
      shift[a] = map_shift[a];
      grid_scale[a] = map_scale[a] * kGridUnits;
      grid_shift[a] = map_shift[a] * kGridUnits + 0.5;
    }
  }
  int degree = 3;
  bool rational = false;
  // Every point of the run is known to be inside the limit (the caller
  // checked its curve points: a spline lies in their convex hull), so the
  // kernels skip the per-pixel test. The same grid either way.
  bool inside = false;
  int from = 0;  // pixels [from, to)
  int to = 0;
  std::int32_t* x = nullptr;  // the grid row's x, y, t
  std::int32_t* y = nullptr;
  std::int32_t* t = nullptr;
};

// The highest degree the vector kernels take; above it, scalar (the same numbers).
inline constexpr int kMaxVectorDegree = 7;

void fill_run(const Run& run);
// The same with the scalar code only (tests compare the two).
void fill_run_scalar(const Run& run);
// The Highway target fill_run() dispatches to, for logs and benchmarks.
const char* fill_run_target();

}  // namespace stfx::spline_rows
