// SSE4.1 kernels for the interior of a row, where every tap lies inside the
// volume (the caller proves it per row and sends the border pixels through
// the generic clamped path). Coordinates step in 32.32 fixed point; the x
// neighbours of a linear/cubic footprint are adjacent bytes, so one 8-byte
// (linear) or 16-byte (cubic) load per (y, t) row of taps, one pshufb that
// pairs each channel of neighbouring voxels as 16-bit lanes and one pmaddwd
// with 14-bit x weights do the x step; y and t are blended in float.
//
// Included by resampler.cpp only. The functions carry target("sse4.1") and
// run only after a runtime CPU check, so the binary still runs on plain
// x86-64.
#pragma once

#if defined(__x86_64__)
#define STFX_HAVE_X86_KERNELS 1

#include <immintrin.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "sampling/cubic_weights.h"
#include "sampling/kernels_fixed.h"

namespace stfx::kernels {

#define STFX_SSE41 __attribute__((target("sse4.1")))

#define STFX_AVX2 __attribute__((target("avx2,fma")))

inline bool cpu_has_avx2_fma() {
  static const bool has = __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("fma") != 0;
  return has;
}

inline bool cpu_has_sse41() {
  static const bool has = __builtin_cpu_supports("sse4.1") != 0;
  return has;
}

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

STFX_SSE41 inline __m128i load8(const std::uint8_t* p) {
  return _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p));
}
STFX_SSE41 inline __m128i load16(const std::uint8_t* p) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}

// Rounds (floor(v + 0.5); v >= -0.5 here or clamped by packus) and writes C
// bytes; `wide` allows a 4-byte store because the next pixel is written later.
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

template <int C>
STFX_SSE41 void linear_run(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  const __m128i mask = pair_mask<C>(0);
  const __m128 scale = _mm_set1_ps(kWeightScale);
  const Lookahead ahead(w);
  const int last_row = g.h - 1;
  const int last_frame = g.d - 1;
  for (int i = first; i <= last; ++i, w.x += w.dx, w.y += w.dy, w.t += w.dt) {
    const int ix = whole(w.x);
    const int iy = whole(w.y);
    const int it = whole(w.t);
    const int wx1 = fraction_weight(w.x);
    const __m128i wx = _mm_set1_epi32((wx1 << 16) | ((1 << kWeightBits) - wx1));
    const std::size_t y0 = static_cast<std::size_t>(iy) * g.row_bytes + static_cast<std::size_t>(ix) * C;
    const std::size_t y1 = y0 + (iy < last_row ? g.row_bytes : 0);
    const std::uint8_t* f0 = g.frames[it];
    const std::uint8_t* f1 = g.frames[it < last_frame ? it + 1 : it];
    ahead.fetch(g, w, C, true);
    const __m128 a = _mm_cvtepi32_ps(_mm_madd_epi16(_mm_shuffle_epi8(load8(f0 + y0), mask), wx));
    const __m128 b = _mm_cvtepi32_ps(_mm_madd_epi16(_mm_shuffle_epi8(load8(f0 + y1), mask), wx));
    const __m128 c = _mm_cvtepi32_ps(_mm_madd_epi16(_mm_shuffle_epi8(load8(f1 + y0), mask), wx));
    const __m128 d = _mm_cvtepi32_ps(_mm_madd_epi16(_mm_shuffle_epi8(load8(f1 + y1), mask), wx));
    const __m128 fy = _mm_set1_ps(fraction(w.y));
    const __m128 near = _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(b, a), fy));
    const __m128 far = _mm_add_ps(c, _mm_mul_ps(_mm_sub_ps(d, c), fy));
    const __m128 value =
        _mm_mul_ps(_mm_add_ps(near, _mm_mul_ps(_mm_sub_ps(far, near), _mm_set1_ps(fraction(w.t)))), scale);
    store_pixel<C>(row + static_cast<std::size_t>(i) * C, value, i < last);
  }
}

// Nearest: the voxel at floor(p + 0.5), clamped (the half-voxel border).
template <int C>
void nearest_run(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  const std::int64_t half = std::int64_t{1} << 31;
  FixedWalk centre = w;  // rounding = flooring the walk shifted by half a voxel
  centre.x += half;
  centre.y += half;
  centre.t += half;
  const Lookahead ahead(w);
  for (int i = first; i <= last; ++i, w.x += w.dx, w.y += w.dy, w.t += w.dt) {
    const int ix = clampi(whole(w.x + half), g.w - 1);
    const int iy = clampi(whole(w.y + half), g.h - 1);
    const int it = clampi(whole(w.t + half), g.d - 1);
    const std::size_t offset = static_cast<std::size_t>(iy) * g.row_bytes + static_cast<std::size_t>(ix) * C;
    ahead.fetch(g, centre, C, false);
    centre.x += w.dx;
    centre.y += w.dy;
    centre.t += w.dt;
    const std::uint8_t* p = g.frames[it] + offset;
    std::uint8_t* out = row + static_cast<std::size_t>(i) * C;
    if (C == 3 && i < last) {
      std::memcpy(out, p, 4);  // the 4th byte is overwritten by the next pixel
    } else {
      std::memcpy(out, p, C);
    }
  }
}

inline __m128i pack_weights(int lo, int hi) {
  return _mm_set1_epi32(static_cast<int>((static_cast<unsigned>(hi) << 16) | (static_cast<unsigned>(lo) & 0xFFFFu)));
}

// One frame's 4x4 taps of a cubic footprint, filtered along x (integer) and y.
STFX_SSE41 inline __m128 cubic_x(const std::uint8_t* p, __m128i mask_a, __m128i mask_b, __m128i wa, __m128i wb) {
  const __m128i taps = load16(p);
  return _mm_cvtepi32_ps(_mm_add_epi32(_mm_madd_epi16(_mm_shuffle_epi8(taps, mask_a), wa),
                                       _mm_madd_epi16(_mm_shuffle_epi8(taps, mask_b), wb)));
}

STFX_SSE41 inline __m128 cubic_plane(const std::uint8_t* f, std::size_t rb, __m128i mask_a, __m128i mask_b, __m128i wa,
                                     __m128i wb, __m128 wy0, __m128 wy1, __m128 wy2, __m128 wy3) {
  const __m128 r0 = _mm_mul_ps(cubic_x(f, mask_a, mask_b, wa, wb), wy0);
  const __m128 r1 = _mm_mul_ps(cubic_x(f + rb, mask_a, mask_b, wa, wb), wy1);
  const __m128 r2 = _mm_mul_ps(cubic_x(f + 2 * rb, mask_a, mask_b, wa, wb), wy2);
  const __m128 r3 = _mm_mul_ps(cubic_x(f + 3 * rb, mask_a, mask_b, wa, wb), wy3);
  return _mm_add_ps(_mm_add_ps(r0, r1), _mm_add_ps(r2, r3));
}

// Cubic: the interior keeps all 4x4x4 taps inside, so nothing is clamped.
template <int C>
STFX_SSE41 void cubic_run(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  const __m128i mask_a = pair_mask<C>(0);
  const __m128i mask_b = pair_mask<C>(2 * C);
  const Lookahead ahead(w);
  for (int i = first; i <= last; ++i, w.x += w.dx, w.y += w.dy, w.t += w.dt) {
    const int ix = whole(w.x);
    const int iy = whole(w.y);
    const int it = whole(w.t);
    ahead.fetch(g, w, C, true);
    int wx[4];
    cubic_weights_fixed(fraction(w.x), wx);
    const __m128i wa = pack_weights(wx[0], wx[1]);
    const __m128i wb = pack_weights(wx[2], wx[3]);
    float wy[4];
    float wt[4];
    cubic_weights(fraction(w.y), wy);
    cubic_weights(fraction(w.t), wt);
    const std::size_t base = static_cast<std::size_t>(iy - 1) * g.row_bytes + static_cast<std::size_t>(ix - 1) * C;
    const __m128 wy0 = _mm_set1_ps(wy[0]);
    const __m128 wy1 = _mm_set1_ps(wy[1]);
    const __m128 wy2 = _mm_set1_ps(wy[2]);
    const __m128 wy3 = _mm_set1_ps(wy[3]);
    const std::size_t rb = g.row_bytes;
    const std::uint8_t* const* frames = g.frames + (it - 1);
    const __m128 s0 =
        _mm_mul_ps(cubic_plane(frames[0] + base, rb, mask_a, mask_b, wa, wb, wy0, wy1, wy2, wy3), _mm_set1_ps(wt[0]));
    const __m128 s1 =
        _mm_mul_ps(cubic_plane(frames[1] + base, rb, mask_a, mask_b, wa, wb, wy0, wy1, wy2, wy3), _mm_set1_ps(wt[1]));
    const __m128 s2 =
        _mm_mul_ps(cubic_plane(frames[2] + base, rb, mask_a, mask_b, wa, wb, wy0, wy1, wy2, wy3), _mm_set1_ps(wt[2]));
    const __m128 s3 =
        _mm_mul_ps(cubic_plane(frames[3] + base, rb, mask_a, mask_b, wa, wb, wy0, wy1, wy2, wy3), _mm_set1_ps(wt[3]));
    const __m128 sum = _mm_add_ps(_mm_add_ps(s0, s1), _mm_add_ps(s2, s3));
    const __m128 value = _mm_max_ps(_mm_mul_ps(sum, _mm_set1_ps(kWeightScale)), _mm_setzero_ps());
    store_pixel<C>(row + static_cast<std::size_t>(i) * C, _mm_min_ps(value, _mm_set1_ps(255.f)), i < last);
  }
}

// AVX2 + FMA cubic: two rows of taps per 256-bit register, so the x step of
// a frame's 4x4 taps is two loads, two shuffles and two madds per pair of
// rows; the y weights are applied per lane with FMA.
STFX_AVX2 inline __m256 cubic_x2(const std::uint8_t* p, std::size_t rb, __m256i mask_a, __m256i mask_b, __m256i wa,
                                 __m256i wb) {
  const __m256i taps =
      _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p))),
                              _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + rb)), 1);
  return _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_madd_epi16(_mm256_shuffle_epi8(taps, mask_a), wa),
                                             _mm256_madd_epi16(_mm256_shuffle_epi8(taps, mask_b), wb)));
}

STFX_AVX2 inline __m256 cubic_plane2(const std::uint8_t* f, std::size_t rb, __m256i mask_a, __m256i mask_b, __m256i wa,
                                     __m256i wb, __m256 wy01, __m256 wy23) {
  const __m256 upper = _mm256_mul_ps(cubic_x2(f, rb, mask_a, mask_b, wa, wb), wy01);
  return _mm256_fmadd_ps(cubic_x2(f + 2 * rb, rb, mask_a, mask_b, wa, wb), wy23, upper);
}

template <int C>
STFX_AVX2 void cubic_run_avx2(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  const __m256i mask_a = _mm256_broadcastsi128_si256(pair_mask<C>(0));
  const __m256i mask_b = _mm256_broadcastsi128_si256(pair_mask<C>(2 * C));
  const Lookahead ahead(w);
  const std::size_t rb = g.row_bytes;
  for (int i = first; i <= last; ++i, w.x += w.dx, w.y += w.dy, w.t += w.dt) {
    const int ix = whole(w.x);
    const int iy = whole(w.y);
    const int it = whole(w.t);
    ahead.fetch(g, w, C, true);
    int wx[4];
    cubic_weights_fixed(fraction(w.x), wx);
    const __m256i wa = _mm256_set1_epi32(
        static_cast<int>((static_cast<unsigned>(wx[1]) << 16) | (static_cast<unsigned>(wx[0]) & 0xFFFFu)));
    const __m256i wb = _mm256_set1_epi32(
        static_cast<int>((static_cast<unsigned>(wx[3]) << 16) | (static_cast<unsigned>(wx[2]) & 0xFFFFu)));
    float wy[4];
    float wt[4];
    cubic_weights(fraction(w.y), wy);
    cubic_weights(fraction(w.t), wt);
    const __m256 wy01 = _mm256_setr_m128(_mm_set1_ps(wy[0]), _mm_set1_ps(wy[1]));
    const __m256 wy23 = _mm256_setr_m128(_mm_set1_ps(wy[2]), _mm_set1_ps(wy[3]));
    const std::size_t base = static_cast<std::size_t>(iy - 1) * rb + static_cast<std::size_t>(ix - 1) * C;
    const std::uint8_t* const* frames = g.frames + (it - 1);
    __m256 sum =
        _mm256_mul_ps(cubic_plane2(frames[0] + base, rb, mask_a, mask_b, wa, wb, wy01, wy23), _mm256_set1_ps(wt[0]));
    sum = _mm256_fmadd_ps(cubic_plane2(frames[1] + base, rb, mask_a, mask_b, wa, wb, wy01, wy23), _mm256_set1_ps(wt[1]),
                          sum);
    sum = _mm256_fmadd_ps(cubic_plane2(frames[2] + base, rb, mask_a, mask_b, wa, wb, wy01, wy23), _mm256_set1_ps(wt[2]),
                          sum);
    sum = _mm256_fmadd_ps(cubic_plane2(frames[3] + base, rb, mask_a, mask_b, wa, wb, wy01, wy23), _mm256_set1_ps(wt[3]),
                          sum);
    const __m128 folded = _mm_add_ps(_mm256_castps256_ps128(sum), _mm256_extractf128_ps(sum, 1));
    const __m128 value = _mm_max_ps(_mm_mul_ps(folded, _mm_set1_ps(kWeightScale)), _mm_setzero_ps());
    const __m128i rounded = _mm_cvttps_epi32(_mm_add_ps(_mm_min_ps(value, _mm_set1_ps(255.f)), _mm_set1_ps(0.5f)));
    const __m128i bytes = _mm_packus_epi16(_mm_packs_epi32(rounded, rounded), rounded);
    const int word = _mm_cvtsi128_si32(bytes);
    std::memcpy(row + static_cast<std::size_t>(i) * C, &word, (C == 4 || i < last) ? 4 : C);
  }
}

}  // namespace stfx::kernels

#endif
