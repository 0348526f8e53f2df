// The ray caster's sampling (backends/software/ray_march.cpp): the
// trilinear sample of a volume at a point, clamped to the voxel centres'
// range, its unclamped interior form, and the types of four samples of a ray
// at once, whose kernels are in ray_four-inl.h (Highway, per target).
// Internal to the software backend.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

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

// The cells of four consecutive interior samples k .. k + 3
// (ray_four-inl.h's four_cells()).
struct FourCells {
  Ints4 x, y, t;       // the near corner
  Floats4 fx, fy, ft;  // the fractions
};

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

// The voxel pairs (x0, x0 + 1) of four cells as 16-bit lanes: lanes 0..3 of
// y0 are the cells' rows y0 in frame t0, lanes 4..7 in frame t0 + 1; y1 the
// rows y1 (ray_four-inl.h's load_four()).
using Bytes16 = std::uint8_t __attribute__((vector_size(16)));
struct FourPairs {
  Bytes16 y0, y1;
};

// Whether any lane of a comparison's result is true.
inline bool any_lane(Ints4 lanes) {
  std::uint64_t halves[2];
  std::memcpy(halves, &lanes, sizeof halves);
  return (halves[0] | halves[1]) != 0;
}

}  // namespace stfx::ray
