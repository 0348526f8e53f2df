// The fixed-point walk every resampling kernel shares, and the kernels that
// need no particular instruction set (they build for every architecture:
// x86-64 without SSE4.1, aarch64). Coordinates step in 32.32 fixed point;
// the caller proves per row that every tap of [first, last] lies inside the
// volume and sends the border pixels through the generic clamped path.
//
// Included by resampler.cpp, surface_resampler.cpp, the kernels_hwy*.cpp files and kernels_x86.h only.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "sampling/cubic_weights.h"

namespace stfx::kernels {

// Column x starts at (x >> shift) * strip_bytes + (x & mask) * C (see
// resampler.cpp's Geometry); every kernel takes rows (strip_bytes 0) and
// strips.
struct RowGeometry {
  int w, h, d;
  std::size_t row_bytes;
  const std::uint8_t* const* frames;
  int shift;
  int mask;
  std::size_t strip_bytes;
  // frames[t + 1] - frames[t] when that is the same for every t (an offline
  // volume), else 0: the AVX-512 kernel then needs no frame table lookups.
  std::size_t frame_pitch;
};

// The interior the kernels need, in voxel coordinates, per axis: points
// outside it go through the generic path. The margin covers the drift of
// fixed-point stepping (< 1e-5 voxel over 32768 pixels).
inline constexpr double kFixedMargin = 1e-5;

constexpr int kWeightBits = 14;
constexpr float kWeightScale = 1.0f / (1 << kWeightBits);
constexpr double kFixedOne = 4294967296.0;  // 2^32

// A run's position and step in 32.32 fixed point.
struct FixedWalk {
  std::int64_t x, y, t, dx, dy, dt;
};

inline FixedWalk fixed_walk(double sx, double sy, double st, double ux, double uy, double ut, int first) {
  FixedWalk w;
  w.x = std::llround((sx + first * ux) * kFixedOne);
  w.y = std::llround((sy + first * uy) * kFixedOne);
  w.t = std::llround((st + first * ut) * kFixedOne);
  w.dx = std::llround(ux * kFixedOne);
  w.dy = std::llround(uy * kFixedOne);
  w.dt = std::llround(ut * kFixedOne);
  return w;
}

inline int whole(std::int64_t fixed) {
  return static_cast<int>(fixed >> 32);
}  // floor
inline float fraction(std::int64_t fixed) {
  return static_cast<float>(static_cast<std::int32_t>((fixed >> 8) & 0xFFFFFF)) * (1.0f / 16777216.0f);
}
inline int fraction_weight(std::int64_t fixed) {
  return static_cast<int>((fixed >> (32 - kWeightBits)) & ((1 << kWeightBits) - 1));
}
// The 15-bit weight of linear's y and t steps.
inline int fraction_weight15(std::int64_t fixed) {
  return static_cast<int>((fixed >> 17) & 0x7FFF);
}
// p + (q - p) * w / 2^15, rounded (half up): on 8.7 fixed-point values
// (0 .. 255 * 128) it is exactly a 16-bit fixed-point multiply with rounding
// (pmulhrsw on x86, sqrdmulh on arm: Highway's MulFixedPoint15), and the
// result stays between p and q.
inline int lerp15(int p, int q, int w) {
  return p + (((q - p) * w + (1 << 14)) >> 15);
}

inline int clampi(int v, int hi) {
  return v < 0 ? 0 : (v > hi ? hi : v);
}

inline int round_to_int(float v) {
  return static_cast<int>(v + (v >= 0.f ? 0.5f : -0.5f));
}

// Keys a = -0.5 weights in 14-bit fixed point, summing to exactly 1 << 14.
inline void cubic_weights_fixed(float f, int w[4]) {
  const float f2 = f * f;
  const float f3 = f2 * f;
  const float s = 1 << kWeightBits;
  w[0] = round_to_int((-0.5f * f3 + f2 - 0.5f * f) * s);
  w[2] = round_to_int((-1.5f * f3 + 2.0f * f2 + 0.5f * f) * s);
  w[3] = round_to_int((0.5f * f3 - 0.5f * f2) * s);
  w[1] = (1 << kWeightBits) - w[0] - w[2] - w[3];
}

inline std::size_t column_offset(const RowGeometry& g, int x, int channels) {
  return static_cast<std::size_t>(x >> g.shift) * g.strip_bytes +
         static_cast<std::size_t>(x & g.mask) * static_cast<std::size_t>(channels);
}

// An oblique plane enters a new frame every few pixels, at rows the previous
// output row did not touch: cache misses no hardware prefetcher predicts, and
// a loop this short cannot overlap on its own. So each pixel requests the
// lines of the pixel kDistance ahead (only a hint: prefetch never faults).
struct Lookahead {
  static constexpr int kDistance = 16;
  std::int64_t dx, dy, dt;

  explicit Lookahead(const FixedWalk& w, int distance = kDistance)
      : dx(w.dx * distance), dy(w.dy * distance), dt(w.dt * distance) {}

  // Lines of rows y and y+1 of frames t and t+1 at the pixel ahead.
  void fetch(const RowGeometry& g, const FixedWalk& w, int channels, bool two_frames) const {
    const int it = clampi(whole(w.t + dt), g.d - 1);
    const std::size_t offset =
        static_cast<std::size_t>(whole(w.y + dy)) * g.row_bytes + column_offset(g, whole(w.x + dx), channels);
    const std::uint8_t* p = g.frames[it] + offset;
    __builtin_prefetch(p);
    if (two_frames) {
      __builtin_prefetch(p + g.row_bytes);
      const std::uint8_t* q = g.frames[it < g.d - 1 ? it + 1 : it] + offset;
      __builtin_prefetch(q);
      __builtin_prefetch(q + g.row_bytes);
    }
  }
};

// The scalar twins of kernels_hwy.cpp's vector kernels, for C = 1..4
// channels, rows or strips. Compiled only there (with -ffp-contract=off: no
// fused multiply-add changes a rounding on any architecture), so every
// target, the scalar one included, gives the same bytes: each channel as a
// grey volume of that channel would give it.

// Linear, in integers (so every target's bytes are the twin's by
// construction): the taps as 8.7 fixed point (a byte times 128), x filtered
// with the 14-bit weights, (a * (2^14 - wx) + b * wx + 64) >> 7, then y and
// t with 15-bit weights by lerp15(), and the result rounded half up to a
// byte. Each step rounds to within 1/256 of a level and the weights are
// within 2^-14 of the fractions, so the byte is the exact blend's nearest
// except within 0.05 of a half (tests/resampler_test.cpp).
template <int C>
inline void linear_run_fixed(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  constexpr int kOne = 1 << kWeightBits;
  const Lookahead ahead(w);
  const int last_row = g.h - 1;
  const int last_frame = g.d - 1;
  for (int i = first; i <= last; ++i, w.x += w.dx, w.y += w.dy, w.t += w.dt) {
    const int ix = whole(w.x);
    const int iy = whole(w.y);
    const int it = whole(w.t);
    const int wx1 = fraction_weight(w.x);
    const int wx0 = kOne - wx1;
    const std::size_t x0 = column_offset(g, ix, C);
    const std::size_t x1 = column_offset(g, ix + 1, C);
    const std::size_t y0 = static_cast<std::size_t>(iy) * g.row_bytes;
    const std::size_t y1 = y0 + (iy < last_row ? g.row_bytes : 0);
    const std::uint8_t* f0 = g.frames[it];
    const std::uint8_t* f1 = g.frames[it < last_frame ? it + 1 : it];
    ahead.fetch(g, w, C, true);
    const int wy = fraction_weight15(w.y);
    const int wt = fraction_weight15(w.t);
    for (int c = 0; c < C; ++c) {
      const auto pair = [&](const std::uint8_t* p) { return (p[x0 + c] * wx0 + p[x1 + c] * wx1 + 64) >> 7; };
      const int near = lerp15(pair(f0 + y0), pair(f0 + y1), wy);
      const int far = lerp15(pair(f1 + y0), pair(f1 + y1), wy);
      row[static_cast<std::size_t>(i) * C + c] = static_cast<std::uint8_t>((lerp15(near, far, wt) + 64) >> 7);
    }
  }
}

// A pixel's cubic weights at walk position w: along x in 14-bit fixed point
// (cubic_weights_fixed), along y and t in float.
struct CubicWeights {
  int x[4];
  float y[4];
  float t[4];
};
inline CubicWeights cubic_weights_at(const FixedWalk& w) {
  CubicWeights weights{};
  cubic_weights_fixed(fraction(w.x), weights.x);
  cubic_weights(fraction(w.y), weights.y);
  cubic_weights(fraction(w.t), weights.t);
  return weights;
}

// Cubic: x with 14-bit integer weights, each frame's four rows summed in
// pairs, then the four frames in pairs. Every tap of [first, last] is inside
// (the caller clips to 1 .. size - 3 on each axis).
template <int C>
inline void cubic_run_fixed(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  const Lookahead ahead(w);
  for (int i = first; i <= last; ++i, w.x += w.dx, w.y += w.dy, w.t += w.dt) {
    const int ix = whole(w.x);
    const int iy = whole(w.y);
    const int it = whole(w.t);
    ahead.fetch(g, w, C, true);
    const CubicWeights weights = cubic_weights_at(w);
    const int* wx = weights.x;
    const float* wy = weights.y;
    const float* wt = weights.t;
    std::size_t columns[4];
    for (int k = 0; k < 4; ++k) columns[k] = column_offset(g, ix - 1 + k, C);
    for (int c = 0; c < C; ++c) {
      float planes[4];
      for (int k = 0; k < 4; ++k) {
        const std::uint8_t* frame = g.frames[it - 1 + k] + static_cast<std::size_t>(iy - 1) * g.row_bytes + c;
        float rows[4];
        for (int r = 0; r < 4; ++r) {
          const std::uint8_t* p = frame + static_cast<std::size_t>(r) * g.row_bytes;
          const int sum =
              (p[columns[0]] * wx[0] + p[columns[1]] * wx[1]) + (p[columns[2]] * wx[2] + p[columns[3]] * wx[3]);
          rows[r] = static_cast<float>(sum) * wy[r];
        }
        planes[k] = ((rows[0] + rows[1]) + (rows[2] + rows[3])) * wt[k];
      }
      const float sum = (planes[0] + planes[1]) + (planes[2] + planes[3]);
      float value = sum * kWeightScale;
      value = value < 0.f ? 0.f : (value > 255.f ? 255.f : value);
      row[static_cast<std::size_t>(i) * C + c] =
          static_cast<std::uint8_t>(static_cast<int>(value + 0.5f));  // NOLINT(bugprone-incorrect-roundings)
    }
  }
}

// Nearest: the voxel at floor(p + 0.5), clamped (the half-voxel border).
template <int C>
inline void nearest_run_fixed(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  const std::int64_t half = std::int64_t{1} << 31;
  FixedWalk centre = w;  // rounding = flooring the walk shifted by half a voxel
  centre.x += half;
  centre.y += half;
  centre.t += half;
  const Lookahead ahead(w);
  for (int i = first; i <= last; ++i) {
    const int ix = clampi(whole(centre.x), g.w - 1);
    const int iy = clampi(whole(centre.y), g.h - 1);
    const int it = clampi(whole(centre.t), g.d - 1);
    ahead.fetch(g, centre, C, false);
    centre.x += w.dx;
    centre.y += w.dy;
    centre.t += w.dt;
    const std::uint8_t* p = g.frames[it] + static_cast<std::size_t>(iy) * g.row_bytes + column_offset(g, ix, C);
    std::memcpy(row + static_cast<std::size_t>(i) * C, p, C);
  }
}

}  // namespace stfx::kernels
