// The ray caster's sampling kernels (backends/software/ray_caster.cpp): the
// trilinear sample of a volume at a point, clamped to the voxel centres'
// range, its unclamped interior form, the same for four samples of a ray at
// once, and the small vector helpers of the march. Internal to the software
// backend.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <glm/vec3.hpp>

#include "stv/volume.h"

namespace stfx::ray {

struct Grid {
  const std::uint8_t* const* frames = nullptr;
  std::size_t row = 0;
  int channels = 1;
  int w = 0;
  int h = 0;
  int d = 0;
  // Where frames lie evenly spaced (stfx::Volume's one allocation, not
  // wrapped round its ring), frame t is frames[0] + t * pitch: the four-sample
  // path then addresses voxels from frames[0] in 32-bit vector arithmetic
  // instead of reading two frame pointers a sample. 0: not so spaced, or the
  // volume spans 2 GiB or more.
  std::int32_t pitch = 0;
};

// Grid::pitch of a volume's frames.
inline std::int32_t even_pitch(const std::uint8_t* const* frames, std::size_t row, int height, int depth) {
  const std::size_t pitch = even_frame_pitch(frames, depth);
  if (pitch == 0) return 0;
  const std::uint64_t span = static_cast<std::uint64_t>(depth - 1) * pitch + static_cast<std::uint64_t>(height) * row;
  return span < (1ULL << 31) ? static_cast<std::int32_t>(pitch) : 0;
}

// The trilinear cell of a point (clamped to the voxel centres' range).
struct Cell {
  int x0, y0, t0, x1, y1, t1;
  float fx, fy, ft;
};

[[gnu::always_inline]] inline void axis_cell(double p, int size, int& i0, int& i1, float& f) {
  const double c = std::clamp(p, 0.0, static_cast<double>(size - 1));
  i0 = static_cast<int>(c);
  i1 = std::min(i0 + 1, size - 1);
  f = static_cast<float>(c - i0);
}

// The same in float, for the march's hot loop: a view's sample positions
// need no more than float's 2^-12 voxel at 4096 voxels (exact at voxel
// centres, where the oracles of the tests sample).
[[gnu::always_inline]] inline void axis_cell(float p, int size, int& i0, int& i1, float& f) {
  const float c = std::min(std::max(p, 0.0f), static_cast<float>(size - 1));
  i0 = static_cast<int>(c);
  i1 = std::min(i0 + 1, size - 1);
  f = c - static_cast<float>(i0);
}

[[gnu::always_inline]] inline Cell locate(const Grid& g, float x, float y, float t) {
  Cell c{};
  axis_cell(x, g.w, c.x0, c.x1, c.fx);
  axis_cell(y, g.h, c.y0, c.y1, c.fy);
  axis_cell(t, g.d, c.t0, c.t1, c.ft);
  return c;
}

[[gnu::always_inline]] inline Cell locate(const Grid& g, const glm::dvec3& p) {
  Cell c{};
  axis_cell(p.x, g.w, c.x0, c.x1, c.fx);
  axis_cell(p.y, g.h, c.y0, c.y1, c.fy);
  axis_cell(p.z, g.d, c.t0, c.t1, c.ft);
  return c;
}

[[gnu::always_inline]] inline float lerp(float a, float b, float f) {
  return a + (b - a) * f;
}

struct Sample {
  float lum = 0;
  std::array<float, 3> rgb{};
};

// kRgb: channels >= 3, the first three interpolated; else channel 0.
template <bool kRgb>
[[gnu::always_inline]] inline Sample sample(const Grid& g, const Cell& c) {
  const std::size_t ch = static_cast<std::size_t>(g.channels);
  const std::size_t r0 = static_cast<std::size_t>(c.y0) * g.row;
  const std::size_t r1 = static_cast<std::size_t>(c.y1) * g.row;
  const std::size_t o00 = r0 + static_cast<std::size_t>(c.x0) * ch;
  const std::size_t o01 = r0 + static_cast<std::size_t>(c.x1) * ch;
  const std::size_t o10 = r1 + static_cast<std::size_t>(c.x0) * ch;
  const std::size_t o11 = r1 + static_cast<std::size_t>(c.x1) * ch;
  const std::uint8_t* f0 = g.frames[c.t0];
  const std::uint8_t* f1 = g.frames[c.t1];
  const auto channel = [&](std::size_t k) {
    const float a = lerp(lerp(f0[o00 + k], f0[o01 + k], c.fx), lerp(f0[o10 + k], f0[o11 + k], c.fx), c.fy);
    const float b = lerp(lerp(f1[o00 + k], f1[o01 + k], c.fx), lerp(f1[o10 + k], f1[o11 + k], c.fx), c.fy);
    return lerp(a, b, c.ft);
  };
  Sample s;
  if constexpr (kRgb) {
    s.rgb = {channel(0), channel(1), channel(2)};
    s.lum = 0.299f * s.rgb[0] + 0.587f * s.rgb[1] + 0.114f * s.rgb[2];
  } else {
    s.lum = channel(0);
    s.rgb = {s.lum, s.lum, s.lum};
  }
  return s;
}

// The interior form of sample<false>: the cell's far corner is the next
// voxel on every axis (march() checks), so the four x-pairs load together and
// interpolate as one vector. Each lane runs the scalar lerp's operations in its
// order, so the value is the scalar one bit for bit (no FMA in either).
using Floats4 = float __attribute__((vector_size(16)));
using Ints4 = std::int32_t __attribute__((vector_size(16)));

[[gnu::always_inline]] inline float sample_grey_interior(const Grid& g, const Cell& c) {
  const std::size_t offset = static_cast<std::size_t>(c.y0) * g.row + static_cast<std::size_t>(c.x0);
  const std::uint8_t* p0 = g.frames[c.t0] + offset;
  const std::uint8_t* p1 = g.frames[c.t0 + 1] + offset;
  const Ints4 near = {p0[0], p0[g.row], p1[0], p1[g.row]};
  const Ints4 far = {p0[1], p0[g.row + 1], p1[1], p1[g.row + 1]};
  const Floats4 a = __builtin_convertvector(near, Floats4);
  const Floats4 b = __builtin_convertvector(far, Floats4);
  const Floats4 rows = a + (b - a) * c.fx;  // (y0, t0), (y1, t0), (y0, t1), (y1, t1)
  // __builtin_shufflevector: GCC 12 and clang (clang-tidy) both have it.
  const Floats4 even = __builtin_shufflevector(rows, rows, 0, 2, 0, 2);
  const Floats4 odd = __builtin_shufflevector(rows, rows, 1, 3, 1, 3);
  const Floats4 frames = even + (odd - even) * c.fy;  // t0, t1, t0, t1
  return lerp(frames[0], frames[1], c.ft);
}

template <bool kRgb, bool kInterior>
[[gnu::always_inline]] inline Sample sample_at(const Grid& g, const Cell& c) {
  if constexpr (kInterior && !kRgb) {
    Sample s;
    s.lum = sample_grey_interior(g, c);
    s.rgb = {s.lum, s.lum, s.lum};
    return s;
  } else {
    return sample<kRgb>(g, c);
  }
}

// Sample k of a ray lies at base + k * delta, in float (see locate's float
// form): every decision of the march (brick, cell, fast path) reads these
// same positions, so skipping and the fast path never change a sample.
struct Track {
  std::array<float, 3> base{};
  std::array<float, 3> delta{};
  [[nodiscard]] float at(int axis, int k) const {
    return base[static_cast<std::size_t>(axis)] + static_cast<float>(k) * delta[static_cast<std::size_t>(axis)];
  }
};

// The cells of four consecutive interior samples k .. k + 3 (each lane runs
// Track::at's and the interior cell's operations in their order).
struct FourCells {
  Ints4 x, y, t;       // the near corner
  Floats4 fx, fy, ft;  // the fractions
};

[[gnu::always_inline]] inline FourCells four_cells(const Track& tr, int k) {
  const auto kf = __builtin_convertvector((Ints4{0, 1, 2, 3} + k), Floats4);
  const Floats4 x = tr.base[0] + kf * tr.delta[0];
  const Floats4 y = tr.base[1] + kf * tr.delta[1];
  const Floats4 t = tr.base[2] + kf * tr.delta[2];
  FourCells c;
  c.x = __builtin_convertvector(x, Ints4);
  c.y = __builtin_convertvector(y, Ints4);
  c.t = __builtin_convertvector(t, Ints4);
  c.fx = x - __builtin_convertvector(c.x, Floats4);
  c.fy = y - __builtin_convertvector(c.y, Floats4);
  c.ft = t - __builtin_convertvector(c.t, Floats4);
  return c;
}

// Voxels x0 and x0 + 1 as one 16-bit value, x0 in the low byte.
[[gnu::always_inline]] inline std::uint16_t voxel_pair(const std::uint8_t* p) {
  if constexpr (std::endian::native == std::endian::little) {
    std::uint16_t v = 0;
    std::memcpy(&v, p, sizeof v);
    return v;
  } else {
    return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
  }
}

// Eight lanes: grey interpolation runs four cells' two frames side by side
// (on AVX2 one instruction per step, else two).
using Floats8 = float __attribute__((vector_size(32)));
using Ints8 = std::int32_t __attribute__((vector_size(32)));

#if defined(__x86_64__)
// The voxel pairs at at[0..7] + skip as the 16-bit lanes of one register:
// each a pinsrw from memory, the fewest instructions that gather them
// without reading past them.
template <int... kLane>
[[gnu::always_inline]] inline __m128i gather_pairs(const std::uint8_t* const (&at)[8], std::size_t skip,
                                                   std::integer_sequence<int, kLane...>) {
  __m128i pairs = _mm_setzero_si128();
  ((pairs = _mm_insert_epi16(pairs, voxel_pair(at[kLane] + skip), kLane)), ...);
  return pairs;
}

// The voxel pairs of four cells' rows y0 and y1 in frames t0 | t0 + 1, for
// evenly spaced frames (Grid::pitch): each lane's four addresses are its
// offset from frames[0] plus row, pitch and both, so each load is one pinsrw
// addressing [cell + register] and no pointer is read or stored.
template <int... kLane>
[[gnu::always_inline]] inline void strided_pairs(const std::uint8_t* first, Ints4 offset, std::ptrdiff_t row,
                                                 std::ptrdiff_t pitch, __m128i& y0, __m128i& y1,
                                                 std::integer_sequence<int, kLane...>) {
  const std::ptrdiff_t both = row + pitch;
  y0 = _mm_setzero_si128();
  y1 = _mm_setzero_si128();
  const auto lane = [&]<int kI>(std::integral_constant<int, kI>) __attribute__((always_inline)) {
    const std::uint8_t* cell = first + static_cast<std::uint32_t>(offset[kI]);
    y0 = _mm_insert_epi16(y0, voxel_pair(cell), kI);
    y0 = _mm_insert_epi16(y0, voxel_pair(cell + pitch), kI + 4);
    y1 = _mm_insert_epi16(y1, voxel_pair(cell + row), kI);
    y1 = _mm_insert_epi16(y1, voxel_pair(cell + both), kI + 4);
  };
  (lane(std::integral_constant<int, kLane>{}), ...);
}
#endif

// The voxel pairs (x0, x0 + 1) of four cells: lanes 0..3 of y0 are the
// cells' rows y0 in frame t0, lanes 4..7 in frame t0 + 1; y1 the rows y1.
// Every voxel a cell's trilinear sample blends is one of these bytes.
using Bytes16 = std::uint8_t __attribute__((vector_size(16)));
struct FourPairs {
  Bytes16 y0, y1;
};

// The pairs of four interior cells (a frame under 2 GiB: 32-bit offsets).
[[gnu::always_inline]] inline FourPairs load_four(const Grid& g, const FourCells& c) {
  FourPairs p;
#if defined(__x86_64__)
  if (g.pitch != 0) {
    const Ints4 offset = c.t * g.pitch + c.y * static_cast<std::int32_t>(g.row) + c.x;
    __m128i y0, y1;
    strided_pairs(g.frames[0], offset, static_cast<std::ptrdiff_t>(g.row), g.pitch, y0, y1,
                  std::make_integer_sequence<int, 4>{});
    p.y0 = reinterpret_cast<Bytes16>(y0);
    p.y1 = reinterpret_cast<Bytes16>(y1);
    return p;
  }
#endif
  const Ints4 offset = c.y * static_cast<std::int32_t>(g.row) + c.x;
  const std::uint8_t* rows[8];  // the cells' rows y0: in frame t0, then in frame t0 + 1
  for (int i = 0; i < 4; ++i) {
    rows[i] = g.frames[c.t[i]] + offset[i];
    rows[i + 4] = g.frames[c.t[i] + 1] + offset[i];
  }
#if defined(__x86_64__)
  p.y0 = reinterpret_cast<Bytes16>(gather_pairs(rows, 0, std::make_integer_sequence<int, 8>{}));
  p.y1 = reinterpret_cast<Bytes16>(gather_pairs(rows, g.row, std::make_integer_sequence<int, 8>{}));
#else
  constexpr int kLow = std::endian::native == std::endian::little ? 0 : 1;  // x0 in each 16-bit lane's low byte
  for (int i = 0; i < 8; ++i) {
    p.y0[2 * i + kLow] = rows[i][0];
    p.y0[2 * i + 1 - kLow] = rows[i][1];
    p.y1[2 * i + kLow] = rows[i][g.row];
    p.y1[2 * i + 1 - kLow] = rows[i][g.row + 1];
  }
#endif
  return p;
}

// sample_grey_interior for four cells from their pairs, the same value bit
// for bit in each lane: each lane runs the same operations in the same
// order, two steps at a time side by side.
[[gnu::always_inline]] inline Floats4 blend_four(const FourPairs& p, const FourCells& c) {
  using Words8 = std::uint16_t __attribute__((vector_size(16)));
  const Ints8 pairs_y0 = __builtin_convertvector(reinterpret_cast<Words8>(p.y0), Ints8);
  const Ints8 pairs_y1 = __builtin_convertvector(reinterpret_cast<Words8>(p.y1), Ints8);
  const Floats8 fx = __builtin_shufflevector(c.fx, c.fx, 0, 1, 2, 3, 0, 1, 2, 3);
  const Floats8 fy = __builtin_shufflevector(c.fy, c.fy, 0, 1, 2, 3, 0, 1, 2, 3);
  const Floats8 a0 = __builtin_convertvector(pairs_y0 & 255, Floats8);
  const Floats8 b0 = __builtin_convertvector(pairs_y0 >> 8, Floats8);
  const Floats8 a1 = __builtin_convertvector(pairs_y1 & 255, Floats8);
  const Floats8 b1 = __builtin_convertvector(pairs_y1 >> 8, Floats8);
  const Floats8 y0 = a0 + (b0 - a0) * fx;  // rows y0 of frames t0 | t1
  const Floats8 y1 = a1 + (b1 - a1) * fx;  // rows y1
  const Floats8 frames = y0 + (y1 - y0) * fy;
  const Floats4 f0 = __builtin_shufflevector(frames, frames, 0, 1, 2, 3);
  const Floats4 f1 = __builtin_shufflevector(frames, frames, 4, 5, 6, 7);
  return f0 + (f1 - f0) * c.ft;
}

// Whether every voxel of the pairs is at most `limit` (kMax) or at least it:
// then so is every trilinear sample of them (each lerp stays between its two
// ends, in float too: (b - a) * f with f in [0, 1) rounds to no more than
// b - a, and the sum then to no more than b).
template <bool kMax>
[[gnu::always_inline]] inline bool all_within(const FourPairs& p, int limit) {
  if (kMax ? limit < 0 : limit > 255) return false;
  const Bytes16 bound = Bytes16{} + static_cast<std::uint8_t>(limit);
  const Bytes16 beyond = kMax ? (p.y0 > bound) | (p.y1 > bound) : (p.y0 < bound) | (p.y1 < bound);
  std::uint64_t halves[2];
  std::memcpy(halves, &beyond, sizeof halves);
  return (halves[0] | halves[1]) == 0;
}

// The composite tables' index of a luminance: lrint, clamped to a byte.
inline int lut_index(float lum) {
#if defined(__x86_64__)
  const int rounded = _mm_cvtss_si32(_mm_set_ss(lum));  // lrint (the default rounding), without a libm call
#else
  const int rounded = static_cast<int>(std::lrint(lum));
#endif
  return std::clamp(rounded, 0, 255);
}

// lut_index of four luminances.
inline Ints4 lut_indices(Floats4 lums) {
#if defined(__x86_64__)
  const Ints4 rounded = reinterpret_cast<Ints4>(_mm_cvtps_epi32(reinterpret_cast<__m128>(lums)));
  const Ints4 low = rounded < 0 ? Ints4{} : rounded;
  return low > 255 ? Ints4{} + 255 : low;
#else
  return Ints4{lut_index(lums[0]), lut_index(lums[1]), lut_index(lums[2]), lut_index(lums[3])};
#endif
}

// Bit i set where lane i of a comparison's result is true.
inline unsigned lane_bits(Ints4 lanes) {
#if defined(__x86_64__)
  return static_cast<unsigned>(_mm_movemask_ps(reinterpret_cast<__m128>(lanes)));
#else
  return (lanes[0] & 1U) | (lanes[1] & 2U) | (lanes[2] & 4U) | (lanes[3] & 8U);
#endif
}

}  // namespace stfx::ray
