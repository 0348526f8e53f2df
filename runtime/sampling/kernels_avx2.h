// The AVX2 + FMA cubic kernel (RGB, RGBA; where a frame exceeds 2 GiB, or
// the CPU lacks AVX2, the portable kernels run) and the per-block work the
// AVX-512 linear kernel shares (kernels_avx512.h). The per-pixel scalar work
// (three 64-bit fixed-point coordinates, their fractions, the byte offset)
// is done here for eight pixels at once in vector registers, one block ahead
// of the lookahead distance: the block a prefetch is issued for is the block
// the loads consume two blocks later, so the addresses are computed only
// once. Cubic evaluates its weights for eight pixels at once. (A hand-written
// AVX2 linear kernel lived here until the portable one, in integers too,
// measured 1.2x faster.)
//
// Included by resampler.cpp and surface_resampler.cpp only, after kernels_x86.h. The functions carry
// target("avx2,fma") and run only after cpu_has_avx2_fma().
#pragma once

#include "sampling/kernels_x86.h"

#if defined(STFX_HAVE_X86_KERNELS)

#include <algorithm>
#include <limits>

namespace stfx::kernels {

// Blocks between the one a prefetch is issued for and the one consumed: 48
// pixels, several frame changes of an oblique plane, measured best of 2..12.
inline constexpr int kAheadBlocks = 6;

// The byte offsets are 32-bit lanes: a frame must stay under 2 GiB.
inline bool fits_block_offsets(const RowGeometry& g) {
  const double bytes = g.strip_bytes == 0
                           ? static_cast<double>(g.row_bytes) * g.h
                           : static_cast<double>(g.strip_bytes) * static_cast<double>((g.w + g.mask) >> g.shift);
  return bytes < static_cast<double>(std::numeric_limits<std::int32_t>::max());
}

// What the kernels need of eight consecutive pixels.
struct alignas(32) Block {
  std::int32_t offset[8];  // byte offset in the frame of the footprint's first voxel
  std::int32_t frame[8];   // its frame index, clamped (lookahead pixels may lie outside the volume)
  std::int32_t wx[8];      // linear: (w1 << 16) | w0, 14-bit x weights
  std::int32_t wy[8];      // linear: 15-bit y and t weights
  std::int32_t wt[8];
  std::int32_t column[8];  // the first voxel's column inside its strip
  int straddle;            // bit p: pixel p's x taps run into the next strip (never in row order)
};

// What a voxel's address gains when its column runs past the end of the
// strip: column mask + 1 of a strip is column 0 of the next.
template <int C>
inline std::size_t strip_jump(const RowGeometry& g) {
  return g.strip_bytes - static_cast<std::size_t>(g.mask + 1) * C;
}

// Eight pixels' 32.32 coordinates as two vectors of four 64-bit lanes per
// axis, pixels {0, 1, 4, 5} and {2, 3, 6, 7}: the 32-bit halves of the pair
// then interleave (shufps) straight into pixel order 0..7.
struct Walk8 {
  __m256i xa, xb, ya, yb, ta, tb;
  __m256i sx, sy, st;  // eight steps

  STFX_AVX2 static void lanes(std::int64_t start, std::int64_t d, __m256i& a, __m256i& b) {
    const __m256i s = _mm256_set1_epi64x(start);
    a = _mm256_add_epi64(s, _mm256_setr_epi64x(0, d, 4 * d, 5 * d));
    b = _mm256_add_epi64(s, _mm256_setr_epi64x(2 * d, 3 * d, 6 * d, 7 * d));
  }

  STFX_AVX2 Walk8(const FixedWalk& w, std::int64_t bias) {
    lanes(w.x + bias, w.dx, xa, xb);
    lanes(w.y + bias, w.dy, ya, yb);
    lanes(w.t + bias, w.dt, ta, tb);
    sx = _mm256_set1_epi64x(8 * w.dx);
    sy = _mm256_set1_epi64x(8 * w.dy);
    st = _mm256_set1_epi64x(8 * w.dt);
  }

  STFX_AVX2 void advance() {
    xa = _mm256_add_epi64(xa, sx);
    xb = _mm256_add_epi64(xb, sx);
    ya = _mm256_add_epi64(ya, sy);
    yb = _mm256_add_epi64(yb, sy);
    ta = _mm256_add_epi64(ta, st);
    tb = _mm256_add_epi64(tb, st);
  }
};

// Integer (floor) and fraction halves of eight 32.32 coordinates, in pixel order.
STFX_AVX2 inline __m256i whole8(__m256i a, __m256i b) {
  return _mm256_castps_si256(_mm256_shuffle_ps(_mm256_castsi256_ps(a), _mm256_castsi256_ps(b), 0xDD));
}
STFX_AVX2 inline __m256i fraction8(__m256i a, __m256i b) {
  return _mm256_castps_si256(_mm256_shuffle_ps(_mm256_castsi256_ps(a), _mm256_castsi256_ps(b), 0x88));
}
STFX_AVX2 inline __m256 unit8(__m256i fraction) {  // 0.32 fixed -> float in [0, 1)
  return _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(fraction, 8)), _mm256_set1_ps(1.0f / 16777216.0f));
}

// Offsets and frames of a block, frames clamped to [0, max_frame]; `taps`
// voxels along x from the first, which may straddle two strips.
template <int C>
STFX_AVX2 inline void block_offsets_at(const RowGeometry& g, __m256i ix, __m256i iy, __m256i it, int max_frame,
                                       int taps, Block& b) {
  const __m256i column = _mm256_and_si256(ix, _mm256_set1_epi32(g.mask));
  const __m256i strip = _mm256_srl_epi32(ix, _mm_cvtsi32_si128(g.shift));
  const __m256i in_frame = _mm256_add_epi32(_mm256_mullo_epi32(iy, _mm256_set1_epi32(static_cast<int>(g.row_bytes))),
                                            _mm256_mullo_epi32(column, _mm256_set1_epi32(C)));
  const __m256i offset =
      _mm256_add_epi32(in_frame, _mm256_mullo_epi32(strip, _mm256_set1_epi32(static_cast<int>(g.strip_bytes))));
  const __m256i frame = _mm256_min_epi32(_mm256_max_epi32(it, _mm256_setzero_si256()), _mm256_set1_epi32(max_frame));
  _mm256_store_si256(reinterpret_cast<__m256i*>(b.offset), offset);
  _mm256_store_si256(reinterpret_cast<__m256i*>(b.frame), frame);
  _mm256_store_si256(reinterpret_cast<__m256i*>(b.column), column);
  const __m256i last_fitting = _mm256_set1_epi32(g.mask - (taps - 1));
  b.straddle = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(column, last_fitting)));
}

template <int C>
STFX_AVX2 inline void block_offsets(const RowGeometry& g, const Walk8& w, int max_frame, int taps, Block& b) {
  block_offsets_at<C>(g, whole8(w.xa, w.xb), whole8(w.ya, w.yb), whole8(w.ta, w.tb), max_frame, taps, b);
}

// Linear: the block also carries the weights.
template <int C>
STFX_AVX2 inline void linear_block(const RowGeometry& g, const Walk8& w, Block& b) {
  block_offsets<C>(g, w, g.d - 2, 2, b);
  const __m256i w1 = _mm256_srli_epi32(fraction8(w.xa, w.xb), 32 - kWeightBits);
  const __m256i w0 = _mm256_sub_epi32(_mm256_set1_epi32(1 << kWeightBits), w1);
  _mm256_store_si256(reinterpret_cast<__m256i*>(b.wx), _mm256_or_si256(_mm256_slli_epi32(w1, 16), w0));
  _mm256_store_si256(reinterpret_cast<__m256i*>(b.wy), _mm256_srli_epi32(fraction8(w.ya, w.yb), 17));
  _mm256_store_si256(reinterpret_cast<__m256i*>(b.wt), _mm256_srli_epi32(fraction8(w.ta, w.tb), 17));
}

// The same for eight points given one by one (surfaces: 16.16 fixed point,
// kernels_hwy.h's PointRun), the weights their 32-bit fractions' top bits.
template <int C>
STFX_AVX2 inline void linear_block_points(const RowGeometry& g, const std::int32_t* x, const std::int32_t* y,
                                          const std::int32_t* t, Block& b) {
  const __m256i vx = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(x));
  const __m256i vy = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(y));
  const __m256i vt = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(t));
  block_offsets_at<C>(g, _mm256_srai_epi32(vx, 16), _mm256_srai_epi32(vy, 16), _mm256_srai_epi32(vt, 16), g.d - 2, 2,
                      b);
  const __m256i w1 = _mm256_srli_epi32(_mm256_slli_epi32(vx, 16), 32 - kWeightBits);
  const __m256i w0 = _mm256_sub_epi32(_mm256_set1_epi32(1 << kWeightBits), w1);
  _mm256_store_si256(reinterpret_cast<__m256i*>(b.wx), _mm256_or_si256(_mm256_slli_epi32(w1, 16), w0));
  _mm256_store_si256(reinterpret_cast<__m256i*>(b.wy), _mm256_srli_epi32(_mm256_slli_epi32(vy, 16), 17));
  _mm256_store_si256(reinterpret_cast<__m256i*>(b.wt), _mm256_srli_epi32(_mm256_slli_epi32(vt, 16), 17));
}

// The footprints of a block ahead: every other pixel, as nearest.
inline void prefetch_linear_block(const Block& next, const std::uint8_t* const* frames, std::size_t rb) {
  for (int p = 0; p < 8; p += 2) {
    const std::uint8_t* f0 = frames[next.frame[p]] + next.offset[p];
    const std::uint8_t* f1 = frames[next.frame[p] + 1] + next.offset[p];
    __builtin_prefetch(f0);
    __builtin_prefetch(f0 + rb);
    __builtin_prefetch(f1);
    __builtin_prefetch(f1 + rb);
  }
}

// Cubic: the block carries the footprint's corner (ix - 1, iy - 1, it - 1)
// and the Keys weights of all three axes, evaluated eight pixels at a time.
struct alignas(32) CubicBlock {
  Block corner;
  std::int32_t wa[8];  // (w1 << 16) | w0 and (w3 << 16) | w2, 14-bit x weights
  std::int32_t wb[8];
  float wy[8][4];  // per pixel, so one 16-byte broadcast gives all four
  float wt[8][4];
};

// Keys a = -0.5 weights of eight fractions.
STFX_AVX2 inline void keys8(__m256 f, __m256& w0, __m256& w1, __m256& w2, __m256& w3) {
  const __m256 f2 = _mm256_mul_ps(f, f);
  const __m256 f3 = _mm256_mul_ps(f2, f);
  const __m256 half = _mm256_set1_ps(0.5f);
  w0 = _mm256_fmsub_ps(half, _mm256_sub_ps(f2, f3), _mm256_mul_ps(half, _mm256_sub_ps(f, f2)));  // -f3/2 + f2 - f/2
  w3 = _mm256_mul_ps(half, _mm256_sub_ps(f3, f2));                                               // f3/2 - f2/2
  w2 = _mm256_fmadd_ps(_mm256_set1_ps(-1.5f), f3, _mm256_fmadd_ps(_mm256_set1_ps(2.f), f2, _mm256_mul_ps(half, f)));
  w1 = _mm256_sub_ps(_mm256_sub_ps(_mm256_sub_ps(_mm256_set1_ps(1.f), w0), w2), w3);  // the weights sum to 1
}

// Eight pixels' four weights, transposed to one 16-byte row per pixel.
STFX_AVX2 inline void store_rows(float (*rows)[4], __m256 w0, __m256 w1, __m256 w2, __m256 w3) {
  const __m256 t0 = _mm256_unpacklo_ps(w0, w1);  // w0a w1a w0b w1b | pixels 4, 5
  const __m256 t1 = _mm256_unpackhi_ps(w0, w1);
  const __m256 t2 = _mm256_unpacklo_ps(w2, w3);
  const __m256 t3 = _mm256_unpackhi_ps(w2, w3);
  const __m256 p04 = _mm256_shuffle_ps(t0, t2, 0x44);  // pixels 0 | 4
  const __m256 p15 = _mm256_shuffle_ps(t0, t2, 0xEE);
  const __m256 p26 = _mm256_shuffle_ps(t1, t3, 0x44);
  const __m256 p37 = _mm256_shuffle_ps(t1, t3, 0xEE);
  _mm_store_ps(rows[0], _mm256_castps256_ps128(p04));
  _mm_store_ps(rows[1], _mm256_castps256_ps128(p15));
  _mm_store_ps(rows[2], _mm256_castps256_ps128(p26));
  _mm_store_ps(rows[3], _mm256_castps256_ps128(p37));
  _mm_store_ps(rows[4], _mm256_extractf128_ps(p04, 1));
  _mm_store_ps(rows[5], _mm256_extractf128_ps(p15, 1));
  _mm_store_ps(rows[6], _mm256_extractf128_ps(p26, 1));
  _mm_store_ps(rows[7], _mm256_extractf128_ps(p37, 1));
}

template <int C>
STFX_AVX2 inline void cubic_block(const RowGeometry& g, const Walk8& w, CubicBlock& b) {
  block_offsets<C>(g, w, g.d - 4, 4, b.corner);  // the walk is biased by -1 voxel
  __m256 w0, w1, w2, w3;
  keys8(unit8(fraction8(w.xa, w.xb)), w0, w1, w2, w3);
  const __m256 s = _mm256_set1_ps(1 << kWeightBits);
  const __m256i x0 = _mm256_cvtps_epi32(_mm256_mul_ps(w0, s));
  const __m256i x2 = _mm256_cvtps_epi32(_mm256_mul_ps(w2, s));
  const __m256i x3 = _mm256_cvtps_epi32(_mm256_mul_ps(w3, s));
  const __m256i x1 =
      _mm256_sub_epi32(_mm256_sub_epi32(_mm256_sub_epi32(_mm256_set1_epi32(1 << kWeightBits), x0), x2), x3);
  const __m256i low = _mm256_set1_epi32(0xFFFF);
  _mm256_store_si256(reinterpret_cast<__m256i*>(b.wa),
                     _mm256_or_si256(_mm256_slli_epi32(x1, 16), _mm256_and_si256(x0, low)));
  _mm256_store_si256(reinterpret_cast<__m256i*>(b.wb),
                     _mm256_or_si256(_mm256_slli_epi32(x3, 16), _mm256_and_si256(x2, low)));
  keys8(unit8(fraction8(w.ya, w.yb)), w0, w1, w2, w3);
  store_rows(b.wy, w0, w1, w2, w3);
  keys8(unit8(fraction8(w.ta, w.tb)), w0, w1, w2, w3);
  store_rows(b.wt, w0, w1, w2, w3);
}

// Pixel p of a block from the first tap of its four frames (rows rb apart).
template <int C>
STFX_AVX2 inline __m128 cubic_taps(const CubicBlock& b, int p, const std::uint8_t* const (&f)[4], std::size_t rb,
                                   __m256i mask_a, __m256i mask_b) {
  const __m256i wa = _mm256_set1_epi32(b.wa[p]);
  const __m256i wb = _mm256_set1_epi32(b.wb[p]);
  const __m256 wy = _mm256_broadcast_ps(reinterpret_cast<const __m128*>(b.wy[p]));
  const __m256 wy01 = _mm256_permutevar8x32_ps(wy, _mm256_setr_epi32(0, 0, 0, 0, 1, 1, 1, 1));
  const __m256 wy23 = _mm256_permutevar8x32_ps(wy, _mm256_setr_epi32(2, 2, 2, 2, 3, 3, 3, 3));
  __m256 sum =
      _mm256_mul_ps(cubic_plane2(f[0], rb, mask_a, mask_b, wa, wb, wy01, wy23), _mm256_broadcast_ss(&b.wt[p][0]));
  sum = _mm256_fmadd_ps(cubic_plane2(f[1], rb, mask_a, mask_b, wa, wb, wy01, wy23), _mm256_broadcast_ss(&b.wt[p][1]),
                        sum);
  sum = _mm256_fmadd_ps(cubic_plane2(f[2], rb, mask_a, mask_b, wa, wb, wy01, wy23), _mm256_broadcast_ss(&b.wt[p][2]),
                        sum);
  sum = _mm256_fmadd_ps(cubic_plane2(f[3], rb, mask_a, mask_b, wa, wb, wy01, wy23), _mm256_broadcast_ss(&b.wt[p][3]),
                        sum);
  const __m128 folded = _mm_add_ps(_mm256_castps256_ps128(sum), _mm256_extractf128_ps(sum, 1));
  // Cubic overshoots: clamp below (truncation must not round up negatives).
  return _mm_max_ps(_mm_fmadd_ps(folded, _mm_set1_ps(kWeightScale), _mm_set1_ps(0.5f)), _mm_setzero_ps());
}

template <int C>
STFX_AVX2 inline __m128 cubic_pixel(const CubicBlock& b, int p, const std::uint8_t* const* frames, std::size_t rb,
                                    __m256i mask_a, __m256i mask_b) {
  const std::uint8_t* const* f = frames + b.corner.frame[p];
  const std::size_t base = static_cast<std::size_t>(b.corner.offset[p]);
  const std::uint8_t* const first[4] = {f[0] + base, f[1] + base, f[2] + base, f[3] + base};
  return cubic_taps<C>(b, p, first, rb, mask_a, mask_b);
}

// A pixel whose four x taps lie in two strips (3 in 64 or fewer): its 4x4x4
// taps copied into one block of rows 16 bytes apart, then filtered as any.
template <int C>
__attribute__((noinline)) STFX_AVX2 __m128 cubic_straddling(const CubicBlock& b, int p,
                                                            const std::uint8_t* const* frames, std::size_t rb,
                                                            std::size_t jump, int mask, __m256i mask_a,
                                                            __m256i mask_b) {
  alignas(16) std::uint8_t taps[4][4][16] = {};
  const std::uint8_t* const* f = frames + b.corner.frame[p];
  const std::size_t base = static_cast<std::size_t>(b.corner.offset[p]);
  const int in_strip = mask - b.corner.column[p] + 1;  // taps before the strip ends
  for (int kt = 0; kt < 4; ++kt) {
    for (int ky = 0; ky < 4; ++ky) {
      const std::uint8_t* row = f[kt] + base + static_cast<std::size_t>(ky) * rb;
      for (int kx = 0; kx < 4; ++kx) {
        const std::size_t at = static_cast<std::size_t>(kx) * C + (kx < in_strip ? 0 : jump);
        std::memcpy(&taps[kt][ky][static_cast<std::size_t>(kx) * C], row + at, C);
      }
    }
  }
  const std::uint8_t* const first[4] = {taps[0][0], taps[1][0], taps[2][0], taps[3][0]};
  return cubic_taps<C>(b, p, first, 16, mask_a, mask_b);
}

template <int C>
STFX_AVX2 void cubic_run_blocks(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  CubicBlock ring[8];
  const int ahead = 4;  // 32 pixels: a cubic pixel costs about four linear ones
  Walk8 walk(w, -(std::int64_t{1} << 32));
  const int count = last - first + 1;
  const int blocks = (count + 7) / 8;
  const std::uint8_t* const* frames = g.frames;
  const std::size_t rb = g.row_bytes;
  const __m256i mask_a = _mm256_broadcastsi128_si256(pair_mask<C>(0));
  const __m256i mask_b = _mm256_broadcastsi128_si256(pair_mask<C>(2 * C));
  const std::size_t jump = strip_jump<C>(g);
  for (int k = 0; k < ahead; ++k, walk.advance()) cubic_block<C>(g, walk, ring[k]);
  std::uint8_t* out = row + static_cast<std::size_t>(first) * C;
  for (int k = 0; k < blocks; ++k) {
    CubicBlock& next = ring[(k + ahead) & 7];
    cubic_block<C>(g, walk, next);
    walk.advance();
    for (int p = 0; p < 8; p += 2) {
      const std::uint8_t* const* f = frames + next.corner.frame[p];
      const std::size_t base = static_cast<std::size_t>(next.corner.offset[p]);
      // The outer rows of all four frames: the two inner rows were the outer
      // rows of the neighbouring output rows (as good as all 16 lines, in
      // half the instructions; the inner rows alone were slower).
      for (int kt = 0; kt < 4; ++kt) {
        __builtin_prefetch(f[kt] + base);
        __builtin_prefetch(f[kt] + base + 3 * rb);
      }
    }
    const CubicBlock& b = ring[k & 7];
    const int n = std::min(8, count - 8 * k);
    for (int p = 0; p < n; ++p, out += C) {
      const __m128 value = __builtin_expect(((b.corner.straddle >> p) & 1) != 0, 0)
                               ? cubic_straddling<C>(b, p, frames, rb, jump, g.mask, mask_a, mask_b)
                               : cubic_pixel<C>(b, p, frames, rb, mask_a, mask_b);
      const __m128i rounded = _mm_cvttps_epi32(value);  // packus clamps
      const int word = _mm_cvtsi128_si32(_mm_packus_epi16(_mm_packs_epi32(rounded, rounded), rounded));
      if (C == 4 || p + 1 < n || k + 1 < blocks) {
        std::memcpy(out, &word, 4);
      } else {
        std::memcpy(out, &word, C);
      }
    }
  }
}

}  // namespace stfx::kernels

#endif
