// AVX-512 linear kernel: the scalar twin's integer arithmetic
// (linear_run_fixed), four pixels per 512-bit register, an x filter of one
// pshufb and one pmaddwd per tap row, so the output bytes are the portable
// kernels' (the tests compare them). The per-block work (coordinates,
// offsets, weights, eight pixels at a time) is kernels_avx2.h's. Where
// frames are evenly spaced (offline volumes) the
// taps are addressed without the frame table, and pixels whose x taps
// straddle two strips are put right after their run (Straddlers) instead of
// being tested for four at a time.
//
// Included by resampler.cpp and surface_resampler.cpp only, after kernels_avx2.h. The function carries
// target("avx512f,avx512bw,avx512vl") and runs only after cpu_has_avx512().
#pragma once

#include "sampling/kernels_avx2.h"

#if defined(STFX_HAVE_X86_KERNELS)

// GCC 12 warns about the _mm512_undefined_* placeholders inside its own
// intrinsics (a known false positive, fixed in GCC 13).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#if !defined(__clang__)  // GCC's own group: clang warns that it does not know it
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace stfx::kernels {

#define STFX_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl,avx2,fma")))

inline bool cpu_has_avx512() {
  static const bool has = cpu_has_avx2_fma() && __builtin_cpu_supports("avx512f") != 0 &&
                          __builtin_cpu_supports("avx512bw") != 0 && __builtin_cpu_supports("avx512vl") != 0;
  return has;
}

// The four tap rows (y, y + 1 of frames t, t + 1) of four pixels.
struct QuadRows {
  const std::uint8_t* row[4][4];  // [pixel][tap row]
};

// (v + 64) >> 7 on 32-bit lanes, as the twin rounds off 7 fraction bits:
// an x filter's 14-bit weighted sums to 8.7 fixed point, and the 8.7 blend
// to a byte.
STFX_AVX512 inline __m512i round_off7(__m512i sum) {
  return _mm512_srli_epi32(_mm512_add_epi32(sum, _mm512_set1_epi32(64)), 7);
}

// One tap row of four pixels, filtered along x: 128-bit lane k is pixel k.
STFX_AVX512 inline __m512i filter_x4(const std::uint8_t* p0, const std::uint8_t* p1, const std::uint8_t* p2,
                                     const std::uint8_t* p3, __m512i mask, __m512i wx) {
  const auto load = [](const std::uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); };
  __m512i taps = _mm512_castsi128_si512(load(p0));
  taps = _mm512_inserti32x4(taps, load(p1), 1);
  taps = _mm512_inserti32x4(taps, load(p2), 2);
  taps = _mm512_inserti32x4(taps, load(p3), 3);
  return round_off7(_mm512_madd_epi16(_mm512_shuffle_epi8(taps, mask), wx));
}

// kernels_fixed.h's lerp15 on 16-bit lanes (vpmulhrsw is its rounded multiply).
STFX_AVX512 inline __m512i lerp15_avx512(__m512i p, __m512i q, __m512i w) {
  return _mm512_add_epi16(p, _mm512_mulhrs_epi16(_mm512_sub_epi16(q, p), w));
}

// The bytes of four pixels (C of each, packed) from their x-filtered tap
// rows: the twin's lerp15 steps (linear_run_fixed).
template <int C>
STFX_AVX512 inline __m128i blend_quad(__m512i t0y0, __m512i t0y1, __m512i t1y0, __m512i t1y1, __m512i wy, __m512i wt) {
  // The twin's lerp15 on the 8.7 values in each 32-bit lane's low half (the
  // high halves stay 0), then rounded half up to a byte (the blend stays <=
  // 255: the saturation clamps nothing).
  const __m512i near = lerp15_avx512(t0y0, t0y1, wy);
  const __m512i far = lerp15_avx512(t1y0, t1y1, wy);
  const __m512i value = round_off7(lerp15_avx512(near, far, wt));
  const __m128i rgba = _mm512_cvtusepi32_epi8(value);
  if constexpr (C == 4) {
    return rgba;
  } else {
    return _mm_shuffle_epi8(rgba, _mm_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1));
  }
}

template <int C>
STFX_AVX512 inline __m128i linear_quad_filter(const QuadRows& q, __m512i wx, __m512i wy, __m512i wt, __m512i mask) {
  const auto& r = q.row;
  return blend_quad<C>(filter_x4(r[0][0], r[1][0], r[2][0], r[3][0], mask, wx),
                       filter_x4(r[0][1], r[1][1], r[2][1], r[3][1], mask, wx),
                       filter_x4(r[0][2], r[1][2], r[2][2], r[3][2], mask, wx),
                       filter_x4(r[0][3], r[1][3], r[2][3], r[3][3], mask, wx), wy, wt);
}

// For a volume of uniform frame pitch: the four tap rows of pixel k are
// a[k] + {0, rb, pitch, pitch + rb}, no pointer table.
template <int C>
STFX_AVX512 inline __m128i linear_quad_at(const std::uint8_t* const (&a)[4], std::size_t rb, std::size_t pitch,
                                          __m512i wx, __m512i wy, __m512i wt, __m512i mask) {
  const std::size_t d[4] = {0, rb, pitch, pitch + rb};
  return blend_quad<C>(filter_x4(a[0], a[1], a[2], a[3], mask, wx),
                       filter_x4(a[0] + d[1], a[1] + d[1], a[2] + d[1], a[3] + d[1], mask, wx),
                       filter_x4(a[0] + d[2], a[1] + d[2], a[2] + d[2], a[3] + d[2], mask, wx),
                       filter_x4(a[0] + d[3], a[1] + d[3], a[2] + d[3], a[3] + d[3], mask, wx), wy, wt);
}

// The weights of pixels 4 h .. 4 h + 3 of a block, each broadcast over its
// 128-bit lane.
__attribute__((always_inline)) STFX_AVX512 inline void quad_weights(const Block& b, int h, __m512i& wx, __m512i& wy,
                                                                    __m512i& wt) {
  const __m512i pick =
      _mm512_add_epi32(_mm512_setr_epi32(0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3), _mm512_set1_epi32(4 * h));
  wx =
      _mm512_permutexvar_epi32(pick, _mm512_castsi256_si512(_mm256_load_si256(reinterpret_cast<const __m256i*>(b.wx))));
  wy =
      _mm512_permutexvar_epi32(pick, _mm512_castsi256_si512(_mm256_load_si256(reinterpret_cast<const __m256i*>(b.wy))));
  wt =
      _mm512_permutexvar_epi32(pick, _mm512_castsi256_si512(_mm256_load_si256(reinterpret_cast<const __m256i*>(b.wt))));
}

// Pixels 4 h .. 4 h + 3 of a block through the frame table (a ring whose
// frames are not evenly spaced), straddling pixels' taps copied together:
// out of line, so that the uniform-pitch loop keeps its registers.
template <int C>
__attribute__((noinline)) STFX_AVX512 void linear_quad_slow(const Block& b, int h, const std::uint8_t* const* frames,
                                                            std::size_t rb, std::size_t jump, __m512i mask,
                                                            std::uint8_t* out) {
  __m512i wx, wy, wt;
  quad_weights(b, h, wx, wy, wt);
  const int straddle = (b.straddle >> (4 * h)) & 0xF;
  const auto keep = static_cast<__mmask16>((1u << (4 * C)) - 1);
  QuadRows q;
  for (int k = 0; k < 4; ++k) {
    const int p = 4 * h + k;
    const std::uint8_t* f0 = frames[b.frame[p]] + b.offset[p];
    const std::uint8_t* f1 = frames[b.frame[p] + 1] + b.offset[p];
    q.row[k][0] = f0;
    q.row[k][1] = f0 + rb;
    q.row[k][2] = f1;
    q.row[k][3] = f1 + rb;
  }
  alignas(16) std::uint8_t taps[4][4][16];
  for (int k = 0; k < 4; ++k) {
    if (((straddle >> k) & 1) == 0) continue;
    for (int r = 0; r < 4; ++r) {
      std::memset(taps[k][r], 0, 16);
      std::memcpy(taps[k][r], q.row[k][r], C);
      std::memcpy(taps[k][r] + C, q.row[k][r] + C + jump, C);
      q.row[k][r] = taps[k][r];
    }
  }
  _mm_mask_storeu_epi8(out, keep, linear_quad_filter<C>(q, wx, wy, wt, mask));
}

// Pixels 4 h .. 4 h + 3 of a block. With a uniform pitch a straddling pixel
// is written as if it did not straddle; Straddlers puts it right afterwards.
template <int C>
__attribute__((always_inline)) STFX_AVX512 inline void linear_quad(const Block& b, int h,
                                                                   const std::uint8_t* const* frames, std::size_t rb,
                                                                   std::size_t pitch,
                                                                   const std::uint8_t* const* address, std::size_t jump,
                                                                   __m512i mask, std::uint8_t* out) {
  if (pitch == 0) {
    linear_quad_slow<C>(b, h, frames, rb, jump, mask, out);
    return;
  }
  __m512i wx, wy, wt;
  quad_weights(b, h, wx, wy, wt);
  const auto keep = static_cast<__mmask16>((1u << (4 * C)) - 1);
  const std::uint8_t* const* quad = address + std::ptrdiff_t{4} * h;
  const std::uint8_t* const a[4] = {quad[0], quad[1], quad[2], quad[3]};
  _mm_mask_storeu_epi8(out, keep, linear_quad_at<C>(a, rb, pitch, wx, wy, wt, mask));
}

// With a uniform frame pitch, a block's eight first-tap addresses at once:
// frames[0] + frame * pitch + offset.
STFX_AVX512 inline void first_taps(const Block& b, __m512i base, __m512i pitch, const std::uint8_t** into) {
  const __m512i frame = _mm512_cvtepu32_epi64(_mm256_load_si256(reinterpret_cast<const __m256i*>(b.frame)));
  const __m512i offset = _mm512_cvtepu32_epi64(_mm256_load_si256(reinterpret_cast<const __m256i*>(b.offset)));
  const __m512i at = _mm512_add_epi64(_mm512_add_epi64(base, offset), _mm512_mul_epu32(frame, pitch));
  _mm512_store_si512(reinterpret_cast<void*>(into), at);
}

// One tap row of four pixels whose x taps all straddle two strips: the
// second tap's bytes (C .. 2C - 1 of each lane) come from a second load,
// `jump` bytes on, where the next strip continues the row.
template <int C>
STFX_AVX512 inline __m512i filter_x4_straddling(const std::uint8_t* const (&a)[4], std::size_t d, std::size_t jump,
                                                __m512i mask, __m512i wx) {
  const auto load = [](const std::uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); };
  __m512i first = _mm512_castsi128_si512(load(a[0] + d));
  first = _mm512_inserti32x4(first, load(a[1] + d), 1);
  first = _mm512_inserti32x4(first, load(a[2] + d), 2);
  first = _mm512_inserti32x4(first, load(a[3] + d), 3);
  __m512i second = _mm512_castsi128_si512(load(a[0] + d + jump));
  second = _mm512_inserti32x4(second, load(a[1] + d + jump), 1);
  second = _mm512_inserti32x4(second, load(a[2] + d + jump), 2);
  second = _mm512_inserti32x4(second, load(a[3] + d + jump), 3);
  constexpr unsigned long long lane = ((1ULL << C) - 1) << C;
  const __m512i taps = _mm512_mask_blend_epi8(static_cast<__mmask64>(lane * 0x0001000100010001ULL), first, second);
  return round_off7(_mm512_madd_epi16(_mm512_shuffle_epi8(taps, mask), wx));
}

// The pixels of a run whose x taps straddle two strips (1 in 16 in narrow
// strips), put right after the block loop has written them as if they did
// not: recording them costs no branch (a compress and a count per block),
// where testing each four and copying the straddlers' taps together through
// memory cost a third of the kernel's time (even on a plane whose pattern of
// straddlers the branch predictor learns). They are then filtered four at a
// time with their second taps from a second load, so with the same
// arithmetic. (Recording and putting still cost a fifth.)
template <int C>
struct Straddlers {
  static constexpr int kCapacity = 128;  // put when more could not be recorded
  alignas(64) const std::uint8_t* first[kCapacity + 8];
  alignas(64) std::uint8_t* out[kCapacity + 8];
  alignas(32) std::int32_t wx[kCapacity + 8];
  alignas(32) std::int32_t wy[kCapacity + 8];
  alignas(32) std::int32_t wt[kCapacity + 8];
  int count = 0;

  // The straddling pixels of a block whose first taps are `firsts` and whose
  // output starts at `block_out`.
  STFX_AVX512 void record(const Block& b, const std::uint8_t* const* firsts, std::uint8_t* block_out) {
    const auto m = static_cast<__mmask8>(b.straddle);
    constexpr long long c = C;
    const __m512i outs =
        _mm512_add_epi64(_mm512_set1_epi64(static_cast<long long>(reinterpret_cast<std::uintptr_t>(block_out))),
                         _mm512_setr_epi64(0, c, 2 * c, 3 * c, 4 * c, 5 * c, 6 * c, 7 * c));
    const auto* addresses = reinterpret_cast<const void*>(firsts);
    _mm512_storeu_si512(reinterpret_cast<void*>(first + count),
                        _mm512_maskz_compress_epi64(m, _mm512_load_si512(addresses)));
    _mm512_storeu_si512(reinterpret_cast<void*>(out + count), _mm512_maskz_compress_epi64(m, outs));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(wx + count),
                        _mm256_maskz_compress_epi32(m, _mm256_load_si256(reinterpret_cast<const __m256i*>(b.wx))));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(wy + count),
                        _mm256_maskz_compress_epi32(m, _mm256_load_si256(reinterpret_cast<const __m256i*>(b.wy))));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(wt + count),
                        _mm256_maskz_compress_epi32(m, _mm256_load_si256(reinterpret_cast<const __m256i*>(b.wt))));
    count += __builtin_popcount(static_cast<unsigned>(b.straddle));
  }

  STFX_AVX512 void put(std::size_t rb, std::size_t pitch, std::size_t jump, __m512i mask) {
    const __m512i pick = _mm512_setr_epi32(0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3);
    for (int i = 0; i < count; i += 4) {
      const int n = std::min(4, count - i);
      // Lanes past the last straddler repeat it (their bytes are not stored).
      const std::uint8_t* const a[4] = {first[i], first[i + std::min(1, n - 1)], first[i + std::min(2, n - 1)],
                                        first[i + std::min(3, n - 1)]};
      const __m512i w = _mm512_permutexvar_epi32(
          pick, _mm512_castsi128_si512(_mm_loadu_si128(reinterpret_cast<const __m128i*>(wx + i))));
      const __m512i y = _mm512_permutexvar_epi32(
          pick, _mm512_castsi128_si512(_mm_loadu_si128(reinterpret_cast<const __m128i*>(wy + i))));
      const __m512i t = _mm512_permutexvar_epi32(
          pick, _mm512_castsi128_si512(_mm_loadu_si128(reinterpret_cast<const __m128i*>(wt + i))));
      alignas(16) std::uint8_t bytes[16];
      _mm_store_si128(
          reinterpret_cast<__m128i*>(bytes),
          blend_quad<C>(filter_x4_straddling<C>(a, 0, jump, mask, w), filter_x4_straddling<C>(a, rb, jump, mask, w),
                        filter_x4_straddling<C>(a, pitch, jump, mask, w),
                        filter_x4_straddling<C>(a, pitch + rb, jump, mask, w), y, t));
      for (int k = 0; k < n; ++k) std::memcpy(out[i + k], bytes + std::ptrdiff_t{k} * C, C);
    }
    count = 0;
  }
};

// Blocks of eight pixels: from a walk (a plane's row) or from points given
// one by one (a surface's row).
struct WalkBlocks {
  Walk8 walk;
  template <int C>
  STFX_AVX512 void next(const RowGeometry& g, Block& b) {
    linear_block<C>(g, walk, b);
    walk.advance();
  }
};
struct PointBlocks {
  const std::int32_t* x;
  const std::int32_t* y;
  const std::int32_t* t;
  int blocks;  // complete blocks of eight; past them the last one again
  int k = 0;
  template <int C>
  STFX_AVX512 void next(const RowGeometry& g, Block& b) {
    const std::ptrdiff_t at = std::ptrdiff_t{8} * std::min(k, blocks - 1);
    linear_block_points<C>(g, x + at, y + at, t + at, b);
    ++k;
  }
};

// `blocks` complete blocks of eight pixels from `source`, written from
// `out`; the caller finishes the rest with the scalar twin.
template <int C, class Blocks>
STFX_AVX512 void linear_blocks_avx512(const RowGeometry& g, Blocks source, int blocks, std::uint8_t* out) {
  Block ring[16];
  alignas(64) const std::uint8_t* firsts[16][8];  // of each block in the ring, with a uniform pitch
  Straddlers<C> straddlers;
  const int ahead = kAheadBlocks;
  const std::uint8_t* const* frames = g.frames;
  const std::size_t rb = g.row_bytes;
  const std::size_t jump = strip_jump<C>(g);
  const __m512i mask = _mm512_broadcast_i32x4(pair_mask<C>(0));
  // The pitch must fit the 32-bit multiply (frames < 2 GiB apart, as the offsets).
  const std::size_t pitch = g.frame_pitch < (std::size_t{1} << 31) ? g.frame_pitch : 0;
  const __m512i base = _mm512_set1_epi64(static_cast<long long>(reinterpret_cast<std::uintptr_t>(frames[0])));
  const __m512i pitch64 = _mm512_set1_epi64(static_cast<long long>(pitch));
  for (int k = 0; k < ahead; ++k) {
    source.template next<C>(g, ring[k]);
    if (pitch != 0) first_taps(ring[k], base, pitch64, firsts[k]);
  }
  for (int k = 0; k < blocks; ++k, out += std::ptrdiff_t{8} * C) {
    const int slot = (k + ahead) & 15;
    source.template next<C>(g, ring[slot]);
    if (pitch != 0) {
      // The addresses the block will use, so prefetching reads no frame table.
      first_taps(ring[slot], base, pitch64, firsts[slot]);
      // Only rows y + 1, of pixels 0 and 4: row y was row y + 1 of the
      // output row before, so that is where the new lines are (8 % faster
      // than all four rows of every other pixel, in paired runs).
      for (int p = 0; p < 8; p += 4) {
        const std::uint8_t* a = firsts[slot][p];
        __builtin_prefetch(a + rb);
        __builtin_prefetch(a + pitch + rb);
      }
    } else {
      prefetch_linear_block(ring[slot], frames, rb);
    }
    const Block& b = ring[k & 15];
    linear_quad<C>(b, 0, frames, rb, pitch, firsts[k & 15], jump, mask, out);
    linear_quad<C>(b, 1, frames, rb, pitch, firsts[k & 15], jump, mask, out + std::ptrdiff_t{4} * C);
    if (pitch != 0) {
      straddlers.record(b, firsts[k & 15], out);
      if (straddlers.count > Straddlers<C>::kCapacity - 8) straddlers.put(rb, pitch, jump, mask);
    }
  }
  straddlers.put(rb, pitch, jump, mask);
}

// Points given one by one (kernels_hwy.h's PointRun: every one inside the
// kernels' interior), eight at a time through the same blocks as a walk;
// the rest by the scalar twin.
template <int C>
STFX_AVX512 void linear_points_avx512(const RowGeometry& g, const std::int32_t* x, const std::int32_t* y,
                                      const std::int32_t* t, int n, std::uint8_t* out) {
  const int blocks = n / 8;
  if (blocks > 0) linear_blocks_avx512<C>(g, PointBlocks{x, y, t, blocks}, blocks, out);
  for (int k = 8 * blocks; k < n; ++k) {
    const FixedWalk w{std::int64_t{x[k]} << 16, std::int64_t{y[k]} << 16, std::int64_t{t[k]} << 16, 0, 0, 0};
    linear_run_fixed<C>(g, w, k, k, out);
  }
}

template <int C>
STFX_AVX512 void linear_run_avx512(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  const int blocks = (last - first + 1) / 8;
  linear_blocks_avx512<C>(g, WalkBlocks{Walk8(w, 0)}, blocks, row + static_cast<std::size_t>(first) * C);
  const int done = 8 * blocks;
  if (first + done > last) return;
  w.x += done * w.dx;
  w.y += done * w.dy;
  w.t += done * w.dt;
  linear_run_fixed<C>(g, w, first + done, last, row);
}

}  // namespace stfx::kernels

#pragma GCC diagnostic pop

#endif
