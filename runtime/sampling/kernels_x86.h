// What the hand-written AVX2 and AVX-512 kernels (kernels_avx2.h,
// kernels_avx512.h) share: the CPU checks and the pshufb mask that pairs each
// channel of neighbouring voxels as 16-bit lanes for one pmaddwd with 14-bit
// x weights. The portable kernels (kernels_hwy.cpp) replaced the SSE4.1 ones
// that lived here; they give the same bytes.
//
// Included by kernels_avx2.h only. The kernels carry target attributes and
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

#define STFX_AVX2 __attribute__((target("avx2,fma")))

inline bool cpu_has_avx2_fma() {
  static const bool has = __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("fma") != 0;
  return has;
}

// Lanes (R_a, R_b, G_a, G_b, B_a, B_b, A_a, A_b) from two voxels of C channels
// at byte offsets `first` and `first + C`.
template <int C>
STFX_AVX2 inline __m128i pair_mask(int first) {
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

// Cubic's x step, two rows of taps per 256-bit register: a frame's 4x4 taps
// are two loads, two shuffles and two madds per pair of rows; the y weights
// are applied per lane with FMA.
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

}  // namespace stfx::kernels

#endif
