// Per-target helpers of the portable kernels (kernels_hwy.cpp,
// kernels_hwy_cubic.cpp), in Highway's re-includable form: each file's
// foreach_target.h includes this once per target, and the toggled guard
// lets it through each time.
//
// The fixed-point walk is carried as (high, low) 32-bit lane pairs with the
// carry done by hand (the shader's add64), so indices, weights and fractions
// are exactly the scalar twins' (kernels_fixed.h). A tap's C channel bytes
// come from one 32-bit word, gathered with a common base on an offline volume
// or read lane by lane on a ring (its frames have no common base).

// NOLINTNEXTLINE(llvm-header-guard): Highway's per-target toggle, not a guard.
#if defined(STFX_SAMPLING_KERNELS_HWY_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef STFX_SAMPLING_KERNELS_HWY_INL_H_
#undef STFX_SAMPLING_KERNELS_HWY_INL_H_
#else
#define STFX_SAMPLING_KERNELS_HWY_INL_H_
#endif

#include <hwy/highway.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "sampling/kernels_fixed.h"

HWY_BEFORE_NAMESPACE();
namespace stfx::kernels::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The most lanes of any target (AVX-512: 16 int32; SVE up to 2048 bits).
constexpr int kMaxLanes = 64;

// Vectors are plain locals throughout (never members or array elements):
// SVE's vectors are sizeless types.
using D = hn::ScalableTag<std::int32_t>;
using DU = hn::RebindToUnsigned<D>;
using DF = hn::Rebind<float, D>;
using D8 = hn::Rebind<std::uint8_t, D>;
using V = hn::Vec<D>;
using VU = hn::Vec<DU>;
using VF = hn::Vec<DF>;

// Whether every tap of the volume is a 32-bit offset from frames[0]: frames
// evenly spaced (an offline volume) within 2 GiB of the first, so one gather
// with a common base reads a tap row.
HWY_INLINE bool gathers_from_first_frame(const RowGeometry& g) {
  const std::uint64_t span = static_cast<std::uint64_t>(g.frame_pitch) * static_cast<std::uint64_t>(g.d);
  return g.frame_pitch != 0 && span < (std::uint64_t{1} << 31);
}

// Lane k's fixed-point coordinate at + k * step, as the whole part (int32,
// floor) and the 32 fraction bits.
HWY_INLINE void lane_positions(std::int64_t at, std::int64_t step, V& whole, VU& fraction) {
  HWY_ALIGN std::int32_t wholes[kMaxLanes];
  HWY_ALIGN std::uint32_t fractions[kMaxLanes];
  const std::size_t n = hn::Lanes(D());
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t p = at + static_cast<std::int64_t>(k) * step;
    wholes[k] = static_cast<std::int32_t>(p >> 32);
    fractions[k] = static_cast<std::uint32_t>(p);
  }
  whole = hn::Load(D(), wholes);
  fraction = hn::Load(DU(), fractions);
}

// One axis of a walk over a block of lanes: lane k's position at + k * step
// (lane_positions) and the step from one block to the next, Lanes() * step,
// split the same way.
HWY_INLINE void axis_walk(std::int64_t at, std::int64_t step, V& whole, VU& fraction, V& block_whole,
                          VU& block_fraction) {
  lane_positions(at, step, whole, fraction);
  const std::int64_t block = step * static_cast<std::int64_t>(hn::Lanes(D()));
  block_whole = hn::Set(D(), static_cast<std::int32_t>(block >> 32));
  block_fraction = hn::Set(DU(), static_cast<std::uint32_t>(block));
}

// whole.fraction += step on every lane, carrying from the low word.
HWY_INLINE void advance(V& whole, VU& fraction, V step_whole, VU step_fraction) {
  const VU low = hn::Add(fraction, step_fraction);
  const auto carry = hn::RebindMask(D(), hn::Lt(low, fraction));
  fraction = low;
  whole = hn::Add(hn::Add(whole, step_whole), hn::IfThenElseZero(carry, hn::Set(D(), 1)));
}

// The 24 fraction bits a float holds, as fraction() in kernels_fixed.h.
HWY_INLINE VF fraction24(VU fraction) {
  const VF bits = hn::ConvertTo(DF(), hn::BitCast(D(), hn::ShiftRight<8>(fraction)));
  return hn::Mul(bits, hn::Set(DF(), 1.0f / 16777216.0f));
}

// Linear's integer steps (kernels_fixed.h's lerp15) on 16-bit lanes of
// 8.7 fixed-point values: Highway's MulFixedPoint15 is (a * b + 2^14) >> 15
// on every target, so every target gives the twin's bytes.
template <class V16>
HWY_INLINE V16 lerp15_lanes(V16 p, V16 q, V16 w) {
  return hn::Add(p, hn::MulFixedPoint15(hn::Sub(q, p), w));
}

// The 8.7 fixed-point blend rounded half up to a byte (values 0 .. 255 * 128).
template <class V16>
HWY_INLINE V16 rounded_byte(V16 value) {
  return hn::ShiftRight<7>(hn::Add(value, hn::Set(hn::DFromV<V16>(), 64)));
}

// Linear's weights from the fraction words: x's 14-bit weight doubled (the x
// filter (a * (2^14 - w) + b * w + 64) >> 7 is lerp15 with weight 2w), y's and
// t's 15 bits.
HWY_INLINE V x_weight(VU fraction) {
  return hn::BitCast(D(), hn::ShiftLeft<1>(hn::ShiftRight<32 - kWeightBits>(fraction)));
}
HWY_INLINE V weight15(VU fraction) {
  return hn::BitCast(D(), hn::ShiftRight<17>(fraction));
}

#if HWY_TARGET != HWY_SCALAR
// Byte offset of column x in a row: strip * strip_bytes + (x & mask) * C.
template <int C>
HWY_INLINE V column(V x, const RowGeometry& g) {
  const V strip = hn::ShiftRightSame(x, g.shift);
  const V inside = hn::And(x, hn::Set(D(), g.mask));
  return hn::Add(hn::Mul(strip, hn::Set(D(), static_cast<std::int32_t>(g.strip_bytes))),
                 C == 1 ? inside : hn::Mul(inside, hn::Set(D(), C)));
}

// Byte c of every lane's 32-bit word.
HWY_INLINE V byte_of(V word, int c) {
  return hn::And(hn::ShiftRightSame(word, 8 * c), hn::Set(D(), 0xFF));
}

// lerp15_lanes on 32-bit lanes whose values lie in the low 16 bits (the high
// halves are 0 and stay 0: 0 - 0, and 0 times a weight whose high half is 0).
HWY_INLINE V lerp15(V p, V q, V w) {
  const hn::Repartition<std::int16_t, D> d16;
  return hn::BitCast(D(), lerp15_lanes(hn::BitCast(d16, p), hn::BitCast(d16, q), hn::BitCast(d16, w)));
}

// Byte c of every lane's 32-bit word as an 8.7 fixed-point tap (times 128).
HWY_INLINE V tap_of(V word, int c) {
  const V moved = c == 0 ? hn::ShiftLeft<7>(word) : hn::ShiftRightSame(word, 8 * c - 7);
  return hn::And(moved, hn::Set(D(), 0x7F80));
}

// Linear's integer blend of a vector of pixels (the scalar twin's steps)
// from the words at their taps: left and right x taps of rows y and y + 1
// in frames t (a, b) and t + 1 (c, e); C channels packed into each lane's
// word, the result's byte c channel c.
template <int C>
HWY_INLINE V blend_linear(V a0, V a1, V b0, V b1, V c0, V c1, V e0, V e1, V wx, V wy, V wt) {
  V packed = hn::Zero(D());
  for (int c = 0; c < C; ++c) {
    const auto along_x = [&](V left, V right) HWY_ATTR __attribute__((always_inline)) {
      return lerp15(tap_of(left, c), tap_of(right, c), wx);
    };
    const V near_plane = lerp15(along_x(a0, a1), along_x(b0, b1), wy);
    const V far_plane = lerp15(along_x(c0, c1), along_x(e0, e1), wy);
    const V value = rounded_byte(lerp15(near_plane, far_plane, wt));
    packed = c == 0 ? value : hn::Or(packed, hn::ShiftLeftSame(value, 8 * c));
  }
  return packed;
}

// Stores a vector of pixels whose C channel bytes are packed into each
// lane's word (channel c in byte c; the bytes above C are ignored).
template <int C>
HWY_INLINE void store_pixels(V packed, std::uint8_t* out) {
  const D8 d8;
  if constexpr (C == 1) {
    hn::StoreU(hn::DemoteTo(d8, hn::And(packed, hn::Set(D(), 0xFF))), d8, out);
  } else if constexpr (C == 2) {
    const V byte = hn::Set(D(), 0xFF);
    hn::StoreInterleaved2(hn::DemoteTo(d8, hn::And(packed, byte)), hn::DemoteTo(d8, byte_of(packed, 1)), d8, out);
  } else if constexpr (C == 3) {
    const V byte = hn::Set(D(), 0xFF);
    hn::StoreInterleaved3(hn::DemoteTo(d8, hn::And(packed, byte)), hn::DemoteTo(d8, byte_of(packed, 1)),
                          hn::DemoteTo(d8, byte_of(packed, 2)), d8, out);
  } else {
    hn::StoreU(hn::BitCast(hn::Repartition<std::uint8_t, D>(), packed), hn::Repartition<std::uint8_t, D>(), out);
  }
}

// Whether every lane lies in one row of one frame (y and t the same in
// every lane) and within 16 columns of the leftmost lane: then `frame`,
// `row` and `lowest` are those, and `from_lowest` each lane's column from
// the leftmost (the grey kernels' 16-byte windows). The cheapest tests
// first: a plane steep in t fails the first.
HWY_INLINE bool in_one_row(V x, V y, V t, int& frame, int& row, int& lowest, V& from_lowest) {
  const D d;
  frame = hn::GetLane(t);
  if (!hn::AllTrue(d, hn::Eq(t, hn::Set(d, frame)))) return false;
  row = hn::GetLane(y);
  if (!hn::AllTrue(d, hn::Eq(y, hn::Set(d, row)))) return false;
  const V least = hn::MinOfLanes(d, x);  // in every lane
  lowest = hn::GetLane(least);
  from_lowest = hn::Sub(x, least);
  return hn::AllTrue(d, hn::Lt(from_lowest, hn::Set(d, 16)));
}

// Prefetches for every fourth pixel of the block at `w` (the lookahead's
// distance ahead of it), then moves `w` past the block.
template <int C>
HWY_INLINE void prefetch_block(const RowGeometry& g, const Lookahead& ahead, FixedWalk& w, int n, bool two_frames) {
  for (int k = 0; k < n; k += 4) {
    ahead.fetch(g, w, C, two_frames);
    w.x += 4 * w.dx;
    w.y += 4 * w.dy;
    w.t += 4 * w.dt;
  }
}

// Pixels i + k of the block at `at` (its first pixel's walk) whose lanes are
// set in `redo`, recomputed one by one by `scalar` (the scalar twin, so the
// bytes are what it gives): the lanes whose taps straddle two strips, whose
// gathered words held the wrong bytes.
template <class Scalar>
HWY_INLINE void redo_lanes(hn::Mask<D> redo, const FixedWalk& at, int i, std::uint8_t* row, const RowGeometry& g,
                           Scalar scalar) {
  if (hn::AllFalse(D(), redo)) return;
  HWY_ALIGN std::int32_t lanes[kMaxLanes];
  hn::Store(hn::VecFromMask(D(), redo), D(), lanes);
  const int n = static_cast<int>(hn::Lanes(D()));
  for (int k = 0; k < n; ++k) {
    if (lanes[k] == 0) continue;
    FixedWalk p = at;
    p.x += k * at.dx;
    p.y += k * at.dy;
    p.t += k * at.dt;
    scalar(g, p, i + k, i + k, row);
  }
}

// The 32-bit word at each lane's byte offset in its own frame, read lane by
// lane (a ring's frames lie anywhere). The volume's tail padding covers the
// 3 bytes a word may read past the last voxel.
HWY_INLINE V words_by_lane(const RowGeometry& g, const std::int32_t* frame, V offset) {
  HWY_ALIGN std::int32_t offsets[kMaxLanes];
  HWY_ALIGN std::int32_t words[kMaxLanes];
  hn::Store(offset, D(), offsets);
  const int n = static_cast<int>(hn::Lanes(D()));
  for (int k = 0; k < n; ++k) {
    std::memcpy(&words[k], g.frames[frame[k]] + static_cast<std::uint32_t>(offsets[k]), 4);
  }
  return hn::Load(D(), words);
}

// Where the taps of a block come from: one gather with a common base (an
// offline volume, frames evenly spaced within 2 GiB of the first: offsets
// include the frame), or lane by lane through the frame table (a ring).
struct TapSource {
  const RowGeometry& g;
  bool gather;
  const std::int32_t* base;
  std::int32_t pitch;                          // gather: frame_pitch
  HWY_ALIGN std::int32_t frame[4][kMaxLanes];  // ring: frame index per lane, per frame tap

  explicit TapSource(const RowGeometry& geometry)
      : g(geometry),
        gather(gathers_from_first_frame(geometry)),
        base(reinterpret_cast<const std::int32_t*>(geometry.frames[0])),
        pitch(static_cast<std::int32_t>(geometry.frame_pitch)) {}

  // Offset of frame t from frames[0] (gather only).
  [[nodiscard]] HWY_INLINE V frame_offset(V t) const { return hn::Mul(t, hn::Set(D(), pitch)); }

  // The word at offset `at` (within frame tap `k`'s frame) of every lane.
  HWY_INLINE V word(int k, V frame_offset, V at) const {
    if (gather) return hn::GatherOffset(D(), base, hn::Add(frame_offset, at));
    return words_by_lane(g, frame[k], at);
  }
};

// Linear's eight tap words of a vector of pixels (left and right x taps of
// rows y and y + 1 in frames t and t + 1: a, b in t, c, e in t + 1), and
// the byte offsets c0, c1 of the two x taps in a row (where they straddle
// two strips, c1 != c0 + C and a one-word right tap is wrong).
template <int C>
HWY_INLINE void linear_taps(const RowGeometry& g, TapSource& source, V x_whole, V y_whole, V t_whole, V& c0, V& c1,
                            V& a0, V& a1, V& b0, V& b1, V& c0w, V& c1w, V& e0, V& e1) {
  const D d;
  const V row_bytes = hn::Set(d, static_cast<std::int32_t>(g.row_bytes));
  const V one = hn::Set(d, 1);
  const V y0 = hn::Mul(y_whole, row_bytes);
  const V y1 = hn::Add(y0, hn::IfThenElseZero(hn::Lt(y_whole, hn::Set(d, g.h - 1)), row_bytes));
  c0 = column<C>(x_whole, g);
  c1 = column<C>(hn::Add(x_whole, one), g);
  const V far_t = hn::Min(hn::Add(t_whole, one), hn::Set(d, g.d - 1));
  V near = hn::Zero(d);
  V far = near;
  if (source.gather) {
    near = source.frame_offset(t_whole);
    far = source.frame_offset(far_t);
  } else {
    hn::Store(t_whole, d, source.frame[0]);
    hn::Store(far_t, d, source.frame[1]);
  }
  const V left0 = c0;
  const V right0 = c1;
  const auto taps = [&](int k, V frame_offset, V row_offset, V& left, V& right) HWY_ATTR
      __attribute__((always_inline)) {
    left = source.word(k, frame_offset, hn::Add(row_offset, left0));
    if constexpr (2 * C <= 4) {
      right = hn::ShiftRight<8 * C>(left);
    } else {
      right = source.word(k, frame_offset, hn::Add(row_offset, right0));
    }
  };
  taps(0, near, y0, a0, a1);
  taps(0, near, y1, b0, b1);
  taps(1, far, y0, c0w, c1w);
  taps(1, far, y1, e0, e1);
}

// For the kernels of walks stepping exactly one voxel along x (x-t
// cross-sections, frames), whose pixels share their weights: pixels
// [first, last] cut into runs of one strip's columns (rows: one run), whose
// bytes are consecutive. Runs of `n` bytes (the kernel's vector) or more go to
// `block(byte offset of the run's column x in a row + k, out + k)` n bytes at
// a time (the last vector overlapping the one before, with the
// same bytes), then to `edges(i, end, x)`, which redoes the pixels whose taps
// reached into a neighbouring strip; shorter runs go to `twin(i, end)`.
template <int C, class Twin, class Block, class Edges>
HWY_INLINE void along_x_strips(const RowGeometry& g, const FixedWalk& w, int first, int last, std::uint8_t* row, int n,
                               Twin twin, Block block, Edges edges) {
  for (int i = first; i <= last;) {
    const int x = whole(w.x) + (i - first);
    const int end = std::min(last, i + (g.mask - (x & g.mask)));
    const int bytes = (end - i + 1) * C;
    if (bytes < n) {
      twin(i, end);
    } else {
      const std::size_t column = column_offset(g, x, C);
      std::uint8_t* out = row + static_cast<std::size_t>(i) * C;
      for (int k = 0; k < bytes; k += n) {
        const int from = std::min(k, bytes - n);
        block(column + static_cast<std::size_t>(from), out + from);
      }
      edges(i, end, x);
    }
    i = end + 1;
  }
}

// Pixels [from, to] by the scalar twin `scalar`, of the walk `w` whose pixel
// is `first`.
template <class Scalar>
HWY_INLINE void twin_pixels(Scalar scalar, const RowGeometry& g, const FixedWalk& w, int first, int from, int to,
                            std::uint8_t* row) {
  FixedWalk at = w;
  at.x += static_cast<std::int64_t>(from - first) * w.dx;
  at.y += static_cast<std::int64_t>(from - first) * w.dy;
  at.t += static_cast<std::int64_t>(from - first) * w.dt;
  scalar(g, at, from, to, row);
}

#endif  // HWY_TARGET != HWY_SCALAR

// A kernel for each channel count, as plain functions (what HWY_EXPORT takes).
// (The argument is pasted into names: it cannot be parenthesised.)
// NOLINTBEGIN(bugprone-macro-parentheses)
#define STFX_PER_CHANNELS(kernel)                                                             \
  void kernel##1(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) { \
    kernel<1>(g, w, first, last, row);                                                        \
  }                                                                                           \
  void kernel##2(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) { \
    kernel<2>(g, w, first, last, row);                                                        \
  }                                                                                           \
  void kernel##3(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) { \
    kernel<3>(g, w, first, last, row);                                                        \
  }                                                                                           \
  void kernel##4(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) { \
    kernel<4>(g, w, first, last, row);                                                        \
  }
// NOLINTEND(bugprone-macro-parentheses)

}  // namespace stfx::kernels::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // STFX_SAMPLING_KERNELS_HWY_INL_H_ toggle
