// Kernels written once with Google Highway (libhwy) and compiled for every
// SIMD target of the architecture, the best this CPU runs picked at run time
// (x86: SSE4, AVX2, AVX-512; arm: NEON, SVE; anything else: scalar). Each
// gives exactly the bytes of its scalar twin in kernels_fixed.h on every
// target (tests/resampler_test.cpp checks each target this CPU runs).
//
// Included by resampler.cpp, colour.cpp and the kernels_hwy*.cpp files only.
#pragma once

#include <cstdint>

#include "sampling/kernels_fixed.h"

namespace stfx::kernels {

// nearest_run_fixed, linear_run_fixed and cubic_run_fixed (kernels_fixed.h)
// for `channels` (1..4) channels, a vector of pixels at a time, on the best
// target this CPU runs.
void nearest_run_simd(int channels, const RowGeometry& g, const FixedWalk& w, int first, int last, std::uint8_t* row);
void linear_run_simd(int channels, const RowGeometry& g, const FixedWalk& w, int first, int last, std::uint8_t* row);
void cubic_run_simd(int channels, const RowGeometry& g, const FixedWalk& w, int first, int last, std::uint8_t* row);

// linear_run_simd and cubic_run_simd where the walk steps exactly one voxel
// along x and not at all along y and t (w.dx == 2^32, w.dy == w.dt == 0):
// the same bytes, read as whole rows.
void linear_along_x_simd(int channels, const RowGeometry& g, const FixedWalk& w, int first, int last,
                         std::uint8_t* row);
void cubic_along_x_simd(int channels, const RowGeometry& g, const FixedWalk& w, int first, int last, std::uint8_t* row);
inline bool walks_along_x(const FixedWalk& w) {
  return w.dx == (std::int64_t{1} << 32) && w.dy == 0 && w.dt == 0;
}

// Points given one by one, not along a walk (surfaces: geometry/
// surface_grid.h): n of them in 16.16 fixed point, every one inside the
// kernels' interior (the caller checks each). Each point's bytes are the
// scalar twin's at that point (its walk standing still there); out holds
// n pixels.
struct PointRun {
  const std::int32_t* x;
  const std::int32_t* y;
  const std::int32_t* t;
  int n;
};
void linear_points_simd(int channels, const RowGeometry& g, const PointRun& points, std::uint8_t* out);
void nearest_points_simd(int channels, const RowGeometry& g, const PointRun& points, std::uint8_t* out);

// Two boxes in 16.16 grid units (bounds included): the kernels' interior
// and the volume (inside it, points outside the interior take the generic
// path; outside it they are background).
struct PointBoxes {
  std::int32_t kernel_lo[3], kernel_hi[3];
  std::int32_t volume_lo[3], volume_hi[3];
};
// Per point of `points`: 2 inside the kernels' box, 1 inside the volume's
// only, 0 outside both (a kernel box inside the volume box).
void classify_points(const PointRun& points, const PointBoxes& boxes, std::uint8_t* out);

// What the *_run_simd dispatchers share (kernels_hwy.cpp, kernels_hwy_cubic.cpp).
using ChannelKernel = void (*)(const RowGeometry&, FixedWalk, int, int, std::uint8_t*);

// Runs kernel `channels` (1..4) of a per-channel table.
inline void run_for_channels(const ChannelKernel (&kernels)[4], int channels, const RowGeometry& g, const FixedWalk& w,
                             int first, int last, std::uint8_t* row) {
  kernels[channels < 1 || channels > 4 ? 3 : channels - 1](g, w, first, last, row);
}

// The vector kernels carry byte offsets within a frame in 32-bit lanes;
// larger frames take the scalar twins.
inline bool frame_offsets_fit(const RowGeometry& g) {
  const std::uint64_t frame_bytes =
      static_cast<std::uint64_t>(g.h) * g.row_bytes + static_cast<std::uint64_t>(g.w >> g.shift) * g.strip_bytes;
  return frame_bytes < (std::uint64_t{1} << 31);
}

// Y, U and V bytes of n pixels of `channels` (1..4) interleaved channels
// (1 and 2: grey, R = G = B; 4: the alpha ignored): for each of the three
// outputs, coefficients holds {bias, cr, cg, cb} in 16-bit fixed point
// (bias including the rounding half), and out = (bias + cr*r + cg*g + cb*b)
// >> 16, which must lie in 0..255.
void yuv_of_pixels(int channels, const std::uint8_t* src, int n, const std::int32_t* coefficients, std::uint8_t* y,
                   std::uint8_t* u, std::uint8_t* v);

// out[c] = (a[2c] + a[2c + 1] + b[2c] + b[2c + 1] + 2) / 4 for c < pairs
// (a and b hold 2 * pairs bytes): the means of the 2x2 blocks of two rows.
void mean_of_pairs(const std::uint8_t* a, const std::uint8_t* b, int pairs, std::uint8_t* out);

}  // namespace stfx::kernels
