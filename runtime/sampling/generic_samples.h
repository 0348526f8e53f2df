// The resampler's generic path, per sample point in double: the border
// pixels of every plane row (resampler.cpp) and the points of surfaces next
// to the volume's edges (surface_resampler.cpp), with the neighbourhood
// clamped at the edges (VTK's Border mode). Internal to sampling/: both
// files are built with -ffp-contract=off, so the float blends round alike on
// every CPU (the GLES shader mirrors them).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "sampling/cubic_weights.h"
#include "sampling/resampler.h"
#include "stv/volume.h"

namespace stfx {
// The limit limit_kernels() put in force (resampler.cpp): the surface
// resampler follows it too.
KernelLimit kernel_limit_now();
}  // namespace stfx

namespace stfx::generic {

// vtkImageReslice's tolerance for points on the border of the extent.
constexpr double kTolerance = 7.62939453125e-06;

using f4 = float __attribute__((vector_size(16)));

inline f4 load4(const std::uint8_t* p) {
#if defined(__SSE2__)
  std::int32_t word = 0;
  std::memcpy(&word, p, 4);
  const __m128i zero = _mm_setzero_si128();
  const __m128i bytes = _mm_cvtsi32_si128(word);
  const __m128i words = _mm_unpacklo_epi8(bytes, zero);
  return reinterpret_cast<f4>(_mm_cvtepi32_ps(_mm_unpacklo_epi16(words, zero)));  // NOLINT
#else
  return f4{static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]), static_cast<float>(p[3])};
#endif
}

using i4 = std::int32_t __attribute__((vector_size(16)));

// Round to nearest (floor(v + 0.5), as VTK) and clamp to 0..255, all lanes at
// once: truncation equals floor once the value is clamped non-negative.
template <int C>
inline void store(std::uint8_t* out, f4 value) {
  const f4 zero = {0.f, 0.f, 0.f, 0.f};
  const f4 top = {255.f, 255.f, 255.f, 255.f};
  f4 v = value + 0.5f;
  v = v < zero ? zero : v;
  v = v > top ? top : v;
  const i4 rounded = __builtin_convertvector(v, i4);
  for (int c = 0; c < C; ++c) out[c] = static_cast<std::uint8_t>(rounded[c]);
}

// Scalar-channel variants for C < 3 avoid the 4-byte loads.
template <int C>
inline f4 load(const std::uint8_t* p) {
  if constexpr (C >= 3) {
    return load4(p);
  } else if constexpr (C == 2) {
    return f4{static_cast<float>(p[0]), static_cast<float>(p[1]), 0.f, 0.f};
  } else {
    return f4{static_cast<float>(p[0]), 0.f, 0.f, 0.f};
  }
}

inline int clampi(int v, int hi) {
  return v < 0 ? 0 : (v > hi ? hi : v);
}

// floor for values >= -1 (sample points are >= -0.5 - tolerance).
inline int floor_pos(double x) {
  return static_cast<int>(x + 1.0) - 1;
}

// Column x of a row starts at (x >> shift) * strip_bytes + (x & mask) * C:
// the strips of a Strips volume, and for row order one strip wider than any
// frame (strip_bytes 0), so both orders share every code path.
struct Geometry {
  int w, h, d;
  std::size_t row_bytes;
  const std::uint8_t* const* frames;
  int shift = 30;
  int mask = (1 << 30) - 1;
  std::size_t strip_bytes = 0;
  std::size_t frame_pitch = 0;  // see kernels::RowGeometry
};

template <int C>
inline std::size_t column(const Geometry& g, int x) {
  return static_cast<std::size_t>(x >> g.shift) * g.strip_bytes + static_cast<std::size_t>(x & g.mask) * C;
}

template <int C>
inline void sample_nearest(const Geometry& g, double x, double y, double t, std::uint8_t* out) {
  const int ix = clampi(floor_pos(x + 0.5), g.w - 1);
  const int iy = clampi(floor_pos(y + 0.5), g.h - 1);
  const int it = clampi(floor_pos(t + 0.5), g.d - 1);
  const std::uint8_t* p = g.frames[it] + static_cast<std::size_t>(iy) * g.row_bytes + column<C>(g, ix);
  std::memcpy(out, p, C);
}

template <int C>
inline void sample_linear(const Geometry& g, double x, double y, double t, std::uint8_t* out) {
  const int ix = floor_pos(x);
  const int iy = floor_pos(y);
  const int it = floor_pos(t);
  const float fx = static_cast<float>(x - ix);
  const float fy = static_cast<float>(y - iy);
  const float ft = static_cast<float>(t - it);
  const std::size_t x0 = column<C>(g, clampi(ix, g.w - 1));
  const std::size_t x1 = column<C>(g, clampi(ix + 1, g.w - 1));
  const std::size_t y0 = static_cast<std::size_t>(clampi(iy, g.h - 1)) * g.row_bytes;
  const std::size_t y1 = static_cast<std::size_t>(clampi(iy + 1, g.h - 1)) * g.row_bytes;
  const std::uint8_t* f0 = g.frames[clampi(it, g.d - 1)];
  const std::uint8_t* f1 = g.frames[clampi(it + 1, g.d - 1)];

  const auto bilinear = [&](const std::uint8_t* f) {
    const f4 a = load<C>(f + y0 + x0);
    const f4 b = load<C>(f + y0 + x1);
    const f4 c = load<C>(f + y1 + x0);
    const f4 d = load<C>(f + y1 + x1);
    const f4 top = a + (b - a) * fx;
    const f4 bottom = c + (d - c) * fx;
    return top + (bottom - top) * fy;
  };
  const f4 near = bilinear(f0);
  const f4 far = bilinear(f1);
  store<C>(out, near + (far - near) * ft);
}

template <int C>
inline void sample_cubic(const Geometry& g, double x, double y, double t, std::uint8_t* out) {
  const int ix = floor_pos(x);
  const int iy = floor_pos(y);
  const int it = floor_pos(t);
  float wx[4], wy[4], wt[4];
  cubic_weights(static_cast<float>(x - ix), wx);
  cubic_weights(static_cast<float>(y - iy), wy);
  cubic_weights(static_cast<float>(t - it), wt);
  std::size_t xs[4], ys[4];
  const std::uint8_t* fs[4];
  for (int k = 0; k < 4; ++k) {
    xs[k] = column<C>(g, clampi(ix - 1 + k, g.w - 1));
    ys[k] = static_cast<std::size_t>(clampi(iy - 1 + k, g.h - 1)) * g.row_bytes;
    fs[k] = g.frames[clampi(it - 1 + k, g.d - 1)];
  }
  // Taps whose weight is exactly zero (samples on a voxel centre) are skipped,
  // which also keeps clamped edge taps from mattering.
  f4 sum = {0.f, 0.f, 0.f, 0.f};
  for (int kt = 0; kt < 4; ++kt) {
    if (wt[kt] == 0.f) continue;
    f4 plane_sum = {0.f, 0.f, 0.f, 0.f};
    for (int ky = 0; ky < 4; ++ky) {
      if (wy[ky] == 0.f) continue;
      const std::uint8_t* row = fs[kt] + ys[ky];
      const f4 line = load<C>(row + xs[0]) * wx[0] + load<C>(row + xs[1]) * wx[1] + load<C>(row + xs[2]) * wx[2] +
                      load<C>(row + xs[3]) * wx[3];
      plane_sum += line * wy[ky];
    }
    sum += plane_sum * wt[kt];
  }
  store<C>(out, sum);
}

inline bool inside(const Geometry& g, double x, double y, double t) {
  return x >= -0.5 - kTolerance && x <= g.w - 0.5 + kTolerance && y >= -0.5 - kTolerance &&
         y <= g.h - 0.5 + kTolerance && t >= -0.5 - kTolerance && t <= g.d - 0.5 + kTolerance;
}

// The geometry of a volume view, in either voxel order.
inline Geometry geometry_of(const VolumeView& volume) {
  Geometry g{volume.width, volume.height, volume.depth, volume.row_bytes, volume.frames};
  if (!volume.rows()) {
    g.shift = std::countr_zero(static_cast<unsigned>(volume.strip_width));
    g.mask = volume.strip_width - 1;
    g.strip_bytes = volume.strip_bytes;
  }
  g.frame_pitch = even_frame_pitch(volume.frames, volume.depth);
  return g;
}

// Every pixel of `out` the background (an empty volume).
inline void fill_background(Image& out, const SampleSettings& settings) {
  const auto channels = static_cast<std::size_t>(out.layout.channels);
  for (int j = 0; j < out.layout.height; ++j) {
    for (int i = 0; i < out.layout.width; ++i) {
      std::memcpy(out.row(j) + static_cast<std::size_t>(i) * channels, settings.background.data(), channels);
    }
  }
}

// Calls sample<C>() for the volume's channel count (1 to 4; more: 4).
template <class Sample>
inline void for_channels(int channels, Sample sample) {
  switch (channels) {
    case 1:
      sample.template operator()<1>();
      break;
    case 2:
      sample.template operator()<2>();
      break;
    case 3:
      sample.template operator()<3>();
      break;
    default:
      sample.template operator()<4>();
      break;
  }
}

}  // namespace stfx::generic
