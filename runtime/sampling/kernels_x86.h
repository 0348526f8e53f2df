// SSE4.1 kernels for the interior of a row (every tap inside along x, so the
// x neighbours are adjacent bytes): one 8-byte (linear) or 16-byte (cubic)
// load per (y, t) row of taps, pshufb to pair each channel of neighbouring
// voxels as 16-bit lanes, pmaddwd with 14-bit fixed-point x weights; the y and
// t steps in float. Included by resampler.cpp only; compiled for SSE4.1 by
// the target attribute and used after a runtime CPU check.
#pragma once

#if defined(__x86_64__) || defined(__i386__)
#define STFX_HAVE_X86_KERNELS 1

#include <immintrin.h>

#include <cstdint>
#include <cstring>

namespace stfx::kernels {

#define STFX_SSE41 __attribute__((target("sse4.1")))

struct RowGeometry {
  int w, h, d;
  std::size_t row_bytes;
  const std::uint8_t* const* frames;
};

inline bool cpu_has_sse41() {
  static const bool has = __builtin_cpu_supports("sse4.1") != 0;
  return has;
}

constexpr int kWeightBits = 14;
constexpr float kWeightScale = 1.0f / (1 << kWeightBits);

// Lanes (R_a, R_b, G_a, G_b, B_a, B_b, A_a, A_b) from two voxels of C channels
// at byte offsets `first` and `first + C`.
template <int C>
STFX_SSE41 inline __m128i pair_mask(int first) {
  alignas(16) std::int8_t m[16];
  for (int c = 0; c < 4; ++c) {
    const bool used = c < C;
    m[4 * c + 0] = used ? static_cast<std::int8_t>(first + c) : -128;
    m[4 * c + 1] = -128;
    m[4 * c + 2] = used ? static_cast<std::int8_t>(first + C + c) : -128;
    m[4 * c + 3] = -128;
  }
  return _mm_load_si128(reinterpret_cast<const __m128i*>(m));
}

STFX_SSE41 inline __m128i load8(const std::uint8_t* p) { return _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)); }
STFX_SSE41 inline __m128i load16(const std::uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }

inline int clampi(int v, int hi) { return v < 0 ? 0 : (v > hi ? hi : v); }

// Writes C bytes; `wide` allows a 4-byte store (the next pixel is written later).
template <int C>
STFX_SSE41 inline void store_pixel(std::uint8_t* out, __m128 value, bool wide) {
  const __m128i rounded = _mm_cvttps_epi32(_mm_add_ps(value, _mm_set1_ps(0.5f)));
  const __m128i bytes = _mm_packus_epi16(_mm_packs_epi32(rounded, rounded), rounded);
  const int word = _mm_cvtsi128_si32(bytes);
  if (C == 4 || wide) {
    std::memcpy(out, &word, 4);
  } else {
    std::memcpy(out, &word, C);
  }
}

// Oblique planes jump to a new frame every few pixels, and rows of frames the
// previous output row did not touch miss every cache level; the hardware
// prefetchers cannot guess those strides, so the taps of the pixel
// kPrefetchDistance ahead are fetched early. (Measured in bench/.)
constexpr int kPrefetchDistance = 12;

inline void prefetch_ahead(const RowGeometry& g, double x, double y, double t, int channels) {
  const int ix = clampi(static_cast<int>(x + 1.0) - 1, g.w - 1);
  const int iy = clampi(static_cast<int>(y + 1.0) - 1, g.h - 2 > 0 ? g.h - 2 : 0);
  const int it = clampi(static_cast<int>(t + 1.0) - 1, g.d - 1);
  const std::uint8_t* f = g.frames[it] + static_cast<std::size_t>(iy) * g.row_bytes + static_cast<std::size_t>(ix) * channels;
  const std::uint8_t* f1 = g.frames[clampi(it + 1, g.d - 1)] + static_cast<std::size_t>(iy) * g.row_bytes +
                           static_cast<std::size_t>(ix) * channels;
  __builtin_prefetch(f);
  __builtin_prefetch(f + g.row_bytes);
  __builtin_prefetch(f1);
  __builtin_prefetch(f1 + g.row_bytes);
}

template <int C>
STFX_SSE41 void linear_run(const RowGeometry& g, double sx, double sy, double st, double ux, double uy, double ut,
                           int first, int last, std::uint8_t* row) {
  const __m128i mask = pair_mask<C>(0);
  for (int i = first; i <= last; ++i) {
    const double x = sx + i * ux;
    const double y = sy + i * uy;
    const double t = st + i * ut;
    const int ix = static_cast<int>(x);  // x >= 0 in the interior
    const int iy = static_cast<int>(y + 1.0) - 1;
    const int it = static_cast<int>(t + 1.0) - 1;
    const int wx1 = static_cast<int>((x - ix) * (1 << kWeightBits) + 0.5);
    const __m128i wx = _mm_set1_epi32(((wx1) << 16) | ((1 << kWeightBits) - wx1));
    const float fy = static_cast<float>(y - iy);
    const float ft = static_cast<float>(t - it);
    const std::size_t xo = static_cast<std::size_t>(ix) * C;
    const std::size_t y0 = static_cast<std::size_t>(clampi(iy, g.h - 1)) * g.row_bytes + xo;
    const std::size_t y1 = static_cast<std::size_t>(clampi(iy + 1, g.h - 1)) * g.row_bytes + xo;
    const std::uint8_t* f0 = g.frames[clampi(it, g.d - 1)];
    const std::uint8_t* f1 = g.frames[clampi(it + 1, g.d - 1)];
    prefetch_ahead(g, x + kPrefetchDistance * ux, y + kPrefetchDistance * uy, t + kPrefetchDistance * ut, C);
    const __m128 a = _mm_cvtepi32_ps(_mm_madd_epi16(_mm_shuffle_epi8(load8(f0 + y0), mask), wx));
    const __m128 b = _mm_cvtepi32_ps(_mm_madd_epi16(_mm_shuffle_epi8(load8(f0 + y1), mask), wx));
    const __m128 c = _mm_cvtepi32_ps(_mm_madd_epi16(_mm_shuffle_epi8(load8(f1 + y0), mask), wx));
    const __m128 d = _mm_cvtepi32_ps(_mm_madd_epi16(_mm_shuffle_epi8(load8(f1 + y1), mask), wx));
    const __m128 vfy = _mm_set1_ps(fy);
    const __m128 near = _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(b, a), vfy));
    const __m128 far = _mm_add_ps(c, _mm_mul_ps(_mm_sub_ps(d, c), vfy));
    const __m128 value = _mm_mul_ps(_mm_add_ps(near, _mm_mul_ps(_mm_sub_ps(far, near), _mm_set1_ps(ft))),
                                    _mm_set1_ps(kWeightScale));
    store_pixel<C>(row + static_cast<std::size_t>(i) * C, value, i < last);
  }
}

// Keys a = -0.5 weights in 14-bit fixed point, summing to exactly 1 << 14.
inline void cubic_weights_fixed(double f, int w[4]) {
  const double f2 = f * f;
  const double f3 = f2 * f;
  const double s = 1 << kWeightBits;
  w[0] = static_cast<int>(std::lround((-0.5 * f3 + f2 - 0.5 * f) * s));
  w[2] = static_cast<int>(std::lround((-1.5 * f3 + 2.0 * f2 + 0.5 * f) * s));
  w[3] = static_cast<int>(std::lround((0.5 * f3 - 0.5 * f2) * s));
  w[1] = (1 << kWeightBits) - w[0] - w[2] - w[3];
}

inline void cubic_weights_float(float f, float w[4]) {
  const float f2 = f * f;
  const float f3 = f2 * f;
  w[0] = -0.5f * f3 + f2 - 0.5f * f;
  w[1] = 1.5f * f3 - 2.5f * f2 + 1.f;
  w[2] = -1.5f * f3 + 2.f * f2 + 0.5f * f;
  w[3] = 0.5f * f3 - 0.5f * f2;
}

inline __m128i pack_weights(int lo, int hi) {
  return _mm_set1_epi32(static_cast<int>((static_cast<unsigned>(hi) << 16) | (static_cast<unsigned>(lo) & 0xFFFFu)));
}

template <int C>
STFX_SSE41 void cubic_run(const RowGeometry& g, double sx, double sy, double st, double ux, double uy, double ut,
                          int first, int last, std::uint8_t* row) {
  const __m128i mask_a = pair_mask<C>(0);
  const __m128i mask_b = pair_mask<C>(2 * C);
  for (int i = first; i <= last; ++i) {
    const double x = sx + i * ux;
    const double y = sy + i * uy;
    const double t = st + i * ut;
    const int ix = static_cast<int>(x);  // x >= 1 in the interior
    const int iy = static_cast<int>(y + 1.0) - 1;
    const int it = static_cast<int>(t + 1.0) - 1;
    int wx[4];
    cubic_weights_fixed(x - ix, wx);
    const __m128i wa = pack_weights(wx[0], wx[1]);
    const __m128i wb = pack_weights(wx[2], wx[3]);
    float wy[4];
    float wt[4];
    cubic_weights_float(static_cast<float>(y - iy), wy);
    cubic_weights_float(static_cast<float>(t - it), wt);
    const std::size_t xo = static_cast<std::size_t>(ix - 1) * C;
    std::size_t ys[4];
    for (int k = 0; k < 4; ++k) ys[k] = static_cast<std::size_t>(clampi(iy - 1 + k, g.h - 1)) * g.row_bytes + xo;
    __m128 sum = _mm_setzero_ps();
    for (int kt = 0; kt < 4; ++kt) {
      if (wt[kt] == 0.f) continue;
      const std::uint8_t* f = g.frames[clampi(it - 1 + kt, g.d - 1)];
      __m128 plane = _mm_setzero_ps();
      for (int ky = 0; ky < 4; ++ky) {
        if (wy[ky] == 0.f) continue;
        const __m128i taps = load16(f + ys[ky]);
        const __m128i line = _mm_add_epi32(_mm_madd_epi16(_mm_shuffle_epi8(taps, mask_a), wa),
                                           _mm_madd_epi16(_mm_shuffle_epi8(taps, mask_b), wb));
        plane = _mm_add_ps(plane, _mm_mul_ps(_mm_cvtepi32_ps(line), _mm_set1_ps(wy[ky])));
      }
      sum = _mm_add_ps(sum, _mm_mul_ps(plane, _mm_set1_ps(wt[kt])));
    }
    const __m128 value = _mm_max_ps(_mm_mul_ps(sum, _mm_set1_ps(kWeightScale)), _mm_setzero_ps());
    store_pixel<C>(row + static_cast<std::size_t>(i) * C, _mm_min_ps(value, _mm_set1_ps(255.f)), i < last);
  }
}

}  // namespace stfx::kernels

#endif
