// Portable SIMD kernels (Google Highway): one source compiled for every
// target Highway knows on this architecture (x86: SSE4, AVX2, AVX-512;
// arm: NEON, SVE; else scalar), the best one this CPU runs chosen at run
// time. See kernels_hwy.h for the contract.
//
// linear_run_grey, vectorised: the 32.32 fixed-point walk is carried as
// (high, low) 32-bit lane pairs with the carry done by hand (the shader's
// add64), so indices, weights and fractions are exactly the scalar kernel's;
// the taps are fetched lane by lane (a gather is no faster than scalar loads
// on these CPUs, and a ring's frames have no common base), and the blend runs
// on whole vectors in the scalar kernel's order. This file is compiled with
// -ffp-contract=off (runtime/CMakeLists.txt): no fused multiply-add may
// change a rounding, so every target gives the scalar kernel's bytes.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sampling/kernels_hwy.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
// foreach_target.h re-includes this file once per target, before highway.h.
#include <hwy/highway.h>

#include "sampling/kernels_hwy.h"
#include "sampling/resampler.h"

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

HWY_INLINE V column(V x, const RowGeometry& g) {
  const V strip = hn::ShiftRightSame(x, g.shift);
  return hn::Add(hn::Mul(strip, hn::Set(D(), static_cast<std::int32_t>(g.strip_bytes))),
                 hn::And(x, hn::Set(D(), g.mask)));
}

// One row of taps filtered along x with the 14-bit weights, as a float.
HWY_INLINE VF filter_x(V left, V right, V wx0, V wx1) {
  return hn::ConvertTo(DF(), hn::Add(hn::Mul(left, wx0), hn::Mul(right, wx1)));
}

// y then t, in the scalar kernel's order; rounded and stored as n bytes.
HWY_INLINE void blend_and_store(VF a, VF b, VF c, VF e, VU fraction_y, VU fraction_t, std::uint8_t* out) {
  const VF fy = fraction24(fraction_y);
  const VF near = hn::Add(a, hn::Mul(hn::Sub(b, a), fy));
  const VF far = hn::Add(c, hn::Mul(hn::Sub(e, c), fy));
  const VF value =
      hn::Mul(hn::Add(near, hn::Mul(hn::Sub(far, near), fraction24(fraction_t))), hn::Set(DF(), kWeightScale));
  // value >= 0: truncation is floor.
  const V rounded = hn::Min(hn::ConvertTo(D(), hn::Add(value, hn::Set(DF(), 0.5f))), hn::Set(D(), 255));
  hn::StoreU(hn::DemoteTo(D8(), rounded), D8(), out);
}

// Prefetches for every fourth pixel of the block at `w` (the lookahead's
// distance ahead of it), then moves `w` past the block.
HWY_INLINE void prefetch_block(const RowGeometry& g, const Lookahead& ahead, FixedWalk& w, int n) {
  for (int k = 0; k < n; k += 4) {
    ahead.fetch(g, w, 1, true);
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

// A tap row's pair (x, x + 1) from one 32-bit gather at `offset` from
// `base`: the low byte and the next one (wrong where the pair straddles two
// strips; those lanes are redone).
HWY_INLINE VF gathered_pair(const std::int32_t* base, V offset, V wx0, V wx1) {
  const V byte = hn::Set(D(), 0xFF);
  const V word = hn::GatherOffset(D(), base, offset);
  return filter_x(hn::And(word, byte), hn::And(hn::ShiftRight<8>(word), byte), wx0, wx1);
}

void LinearRunGrey(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  const D d;
  const int n = static_cast<int>(hn::Lanes(d));
  int i = first;
  if (n > kMaxLanes || n < 4) {
    linear_run_grey(g, w, i, last, row);
    return;
  }
  V x_whole, y_whole, t_whole, sx_whole, sy_whole, st_whole;
  VU x_fraction, y_fraction, t_fraction, sx_fraction, sy_fraction, st_fraction;
  axis_walk(w.x, w.dx, x_whole, x_fraction, sx_whole, sx_fraction);
  axis_walk(w.y, w.dy, y_whole, y_fraction, sy_whole, sy_fraction);
  axis_walk(w.t, w.dt, t_whole, t_fraction, st_whole, st_fraction);
  const V row_bytes = hn::Set(d, static_cast<std::int32_t>(g.row_bytes));
  const V last_row = hn::Set(d, g.h - 1);
  const V last_frame = hn::Set(d, g.d - 1);
  const V one = hn::Set(d, 1);
  const V weight_one = hn::Set(d, 1 << kWeightBits);
  // Evenly spaced frames (an offline volume) within 2 GiB of the first: every
  // tap is an offset from frames[0], and one 32-bit gather fetches a tap and
  // its x neighbour (the next byte, unless the pair straddles two strips).
  // The volume's tail padding covers the gather's 3 bytes past the last voxel.
  const bool gather = gathers_from_first_frame(g);
  const Lookahead ahead(w, gather ? 4 * n : Lookahead::kDistance);
  const auto* base = reinterpret_cast<const std::int32_t*>(g.frames[0]);
  const V pitch = hn::Set(d, static_cast<std::int32_t>(g.frame_pitch));
  HWY_ALIGN std::int32_t near_frame[kMaxLanes], far_frame[kMaxLanes], row0[kMaxLanes], row1[kMaxLanes], col0[kMaxLanes],
      col1[kMaxLanes];
  HWY_ALIGN std::int32_t taps[8][kMaxLanes];
  for (; i + n - 1 <= last; i += n) {
    const V wx1 = hn::BitCast(d, hn::ShiftRight<32 - kWeightBits>(x_fraction));
    const V wx0 = hn::Sub(weight_one, wx1);
    const V y0 = hn::Mul(y_whole, row_bytes);
    const V y1 = hn::Add(y0, hn::IfThenElseZero(hn::Lt(y_whole, last_row), row_bytes));
    const V c0 = column(x_whole, g);
    const V c1 = column(hn::Add(x_whole, one), g);
    if (gather) {
      const FixedWalk at = w;
      prefetch_block(g, ahead, w, n);
      const V near = hn::Mul(t_whole, pitch);
      const V far = hn::Add(near, hn::IfThenElseZero(hn::Lt(t_whole, last_frame), pitch));
      const VF a = gathered_pair(base, hn::Add(near, hn::Add(y0, c0)), wx0, wx1);
      const VF b = gathered_pair(base, hn::Add(near, hn::Add(y1, c0)), wx0, wx1);
      const VF c = gathered_pair(base, hn::Add(far, hn::Add(y0, c0)), wx0, wx1);
      const VF e = gathered_pair(base, hn::Add(far, hn::Add(y1, c0)), wx0, wx1);
      blend_and_store(a, b, c, e, y_fraction, t_fraction, row + i);
      redo_lanes(hn::Ne(c1, hn::Add(c0, one)), at, i, row, g, linear_run_grey);
    } else {
      // A ring: its frames lie anywhere, so the taps are read lane by lane.
      hn::Store(t_whole, d, near_frame);
      hn::Store(hn::Min(hn::Add(t_whole, one), last_frame), d, far_frame);
      hn::Store(y0, d, row0);
      hn::Store(y1, d, row1);
      hn::Store(c0, d, col0);
      hn::Store(c1, d, col1);
      for (int k = 0; k < n; ++k) {
        ahead.fetch(g, w, 1, true);
        w.x += w.dx;
        w.y += w.dy;
        w.t += w.dt;
        const std::uint8_t* f0 = g.frames[near_frame[k]];
        const std::uint8_t* f1 = g.frames[far_frame[k]];
        const std::size_t r0 = static_cast<std::uint32_t>(row0[k]);
        const std::size_t r1 = static_cast<std::uint32_t>(row1[k]);
        const std::size_t x0 = static_cast<std::uint32_t>(col0[k]);
        const std::size_t x1 = static_cast<std::uint32_t>(col1[k]);
        taps[0][k] = f0[r0 + x0];
        taps[1][k] = f0[r0 + x1];
        taps[2][k] = f0[r1 + x0];
        taps[3][k] = f0[r1 + x1];
        taps[4][k] = f1[r0 + x0];
        taps[5][k] = f1[r0 + x1];
        taps[6][k] = f1[r1 + x0];
        taps[7][k] = f1[r1 + x1];
      }
      const auto at = [&](int k) { return hn::Load(d, taps[k]); };
      blend_and_store(filter_x(at(0), at(1), wx0, wx1), filter_x(at(2), at(3), wx0, wx1),
                      filter_x(at(4), at(5), wx0, wx1), filter_x(at(6), at(7), wx0, wx1), y_fraction, t_fraction,
                      row + i);
    }
    advance(x_whole, x_fraction, sx_whole, sx_fraction);
    advance(y_whole, y_fraction, sy_whole, sy_fraction);
    advance(t_whole, t_fraction, st_whole, st_fraction);
  }
  linear_run_grey(g, w, i, last, row);
}

// Keys a = -0.5 weights of the taps at -1, 0, 1, 2 for fractions f, each
// as cubic_weights() evaluates it.
HWY_INLINE void cubic_weights_lanes(VF f, VF& w0, VF& w1, VF& w2, VF& w3) {
  const VF f2 = hn::Mul(f, f);
  const VF f3 = hn::Mul(f2, f);
  const auto k = [](float v) { return hn::Set(DF(), v); };
  w0 = hn::Sub(hn::Add(hn::Mul(k(-0.5f), f3), f2), hn::Mul(k(0.5f), f));
  w1 = hn::Add(hn::Sub(hn::Mul(k(1.5f), f3), hn::Mul(k(2.5f), f2)), k(1.f));
  w2 = hn::Add(hn::Add(hn::Mul(k(-1.5f), f3), hn::Mul(k(2.f), f2)), hn::Mul(k(0.5f), f));
  w3 = hn::Sub(hn::Mul(k(0.5f), f3), hn::Mul(k(0.5f), f2));
}

// round_to_int() of every lane: v rounded half away from zero.
HWY_INLINE V round_lanes(VF v) {
  const VF half = hn::IfThenElse(hn::Ge(v, hn::Zero(DF())), hn::Set(DF(), 0.5f), hn::Set(DF(), -0.5f));
  return hn::ConvertTo(D(), hn::Add(v, half));
}

// cubic_weights_fixed() of every lane: 14 bits, summing to 1 << 14.
HWY_INLINE void cubic_weights_fixed_lanes(VF f, V& w0, V& w1, V& w2, V& w3) {
  const VF f2 = hn::Mul(f, f);
  const VF f3 = hn::Mul(f2, f);
  const auto k = [](float v) { return hn::Set(DF(), v); };
  const VF s = k(static_cast<float>(1 << kWeightBits));
  w0 = round_lanes(hn::Mul(hn::Sub(hn::Add(hn::Mul(k(-0.5f), f3), f2), hn::Mul(k(0.5f), f)), s));
  w2 = round_lanes(hn::Mul(hn::Add(hn::Add(hn::Mul(k(-1.5f), f3), hn::Mul(k(2.0f), f2)), hn::Mul(k(0.5f), f)), s));
  w3 = round_lanes(hn::Mul(hn::Sub(hn::Mul(k(0.5f), f3), hn::Mul(k(0.5f), f2)), s));
  w1 = hn::Sub(hn::Sub(hn::Sub(hn::Set(D(), 1 << kWeightBits), w0), w2), w3);
}

// One row of four taps (bytes x-1 .. x+2 of one 32-bit gather) filtered
// along x, times its y weight.
HWY_INLINE VF cubic_row(const std::int32_t* base, V offset, V w0, V w1, V w2, V w3, VF wy) {
  const V byte = hn::Set(D(), 0xFF);
  const VU word = hn::BitCast(DU(), hn::GatherOffset(D(), base, offset));
  const V b0 = hn::And(hn::BitCast(D(), word), byte);
  const V b1 = hn::And(hn::BitCast(D(), hn::ShiftRight<8>(word)), byte);
  const V b2 = hn::And(hn::BitCast(D(), hn::ShiftRight<16>(word)), byte);
  const V b3 = hn::BitCast(D(), hn::ShiftRight<24>(word));
  const V sum = hn::Add(hn::Add(hn::Mul(b0, w0), hn::Mul(b1, w1)), hn::Add(hn::Mul(b2, w2), hn::Mul(b3, w3)));
  return hn::Mul(hn::ConvertTo(DF(), sum), wy);
}

// Cubic on one channel (cubic_run_grey), a vector of pixels at a time where
// the frames are evenly spaced within 2 GiB (an offline volume): a row's four
// x taps are one gather, and the few pixels whose taps straddle two strips
// are redone by the scalar twin, as is everything on a ring, so the bytes
// are the same.
void CubicRunGrey(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  const D d;
  const int n = static_cast<int>(hn::Lanes(d));
  if (n > kMaxLanes || n < 4 || !gathers_from_first_frame(g)) {
    cubic_run_grey(g, w, first, last, row);
    return;
  }
  int i = first;
  V x_whole, y_whole, t_whole, sx_whole, sy_whole, st_whole;
  VU x_fraction, y_fraction, t_fraction, sx_fraction, sy_fraction, st_fraction;
  axis_walk(w.x, w.dx, x_whole, x_fraction, sx_whole, sx_fraction);
  axis_walk(w.y, w.dy, y_whole, y_fraction, sy_whole, sy_fraction);
  axis_walk(w.t, w.dt, t_whole, t_fraction, st_whole, st_fraction);
  const V row_bytes = hn::Set(d, static_cast<std::int32_t>(g.row_bytes));
  const V pitch = hn::Set(d, static_cast<std::int32_t>(g.frame_pitch));
  const V one = hn::Set(d, 1);
  const V three = hn::Set(d, 3);
  const auto* base = reinterpret_cast<const std::int32_t*>(g.frames[0]);
  const Lookahead ahead(w, 4 * n);
  for (; i + n - 1 <= last; i += n) {
    const V c0 = column(hn::Sub(x_whole, one), g);
    {
      const FixedWalk at = w;
      prefetch_block(g, ahead, w, n);
      V wx0, wx1, wx2, wx3;
      cubic_weights_fixed_lanes(fraction24(x_fraction), wx0, wx1, wx2, wx3);
      VF wy0, wy1, wy2, wy3, wt0, wt1, wt2, wt3;
      cubic_weights_lanes(fraction24(y_fraction), wy0, wy1, wy2, wy3);
      cubic_weights_lanes(fraction24(t_fraction), wt0, wt1, wt2, wt3);
      // Row iy - 1 of frame it - 1, column ix - 1: the footprint's first tap.
      const V corner =
          hn::Add(hn::Add(hn::Mul(hn::Sub(t_whole, one), pitch), hn::Mul(hn::Sub(y_whole, one), row_bytes)), c0);
      const auto plane = [&](V corner_of_frame, VF wt) {
        const VF r0 = cubic_row(base, corner_of_frame, wx0, wx1, wx2, wx3, wy0);
        const VF r1 = cubic_row(base, hn::Add(corner_of_frame, row_bytes), wx0, wx1, wx2, wx3, wy1);
        const V two_rows = hn::Add(row_bytes, row_bytes);
        const VF r2 = cubic_row(base, hn::Add(corner_of_frame, two_rows), wx0, wx1, wx2, wx3, wy2);
        const VF r3 = cubic_row(base, hn::Add(corner_of_frame, hn::Add(two_rows, row_bytes)), wx0, wx1, wx2, wx3, wy3);
        return hn::Mul(hn::Add(hn::Add(r0, r1), hn::Add(r2, r3)), wt);
      };
      const VF s0 = plane(corner, wt0);
      const VF s1 = plane(hn::Add(corner, pitch), wt1);
      const VF s2 = plane(hn::Add(corner, hn::Add(pitch, pitch)), wt2);
      const VF s3 = plane(hn::Add(corner, hn::Add(hn::Add(pitch, pitch), pitch)), wt3);
      const VF sum = hn::Add(hn::Add(s0, s1), hn::Add(s2, s3));
      const VF value =
          hn::Min(hn::Max(hn::Mul(sum, hn::Set(DF(), kWeightScale)), hn::Zero(DF())), hn::Set(DF(), 255.f));
      const V rounded = hn::ConvertTo(d, hn::Add(value, hn::Set(DF(), 0.5f)));
      hn::StoreU(hn::DemoteTo(D8(), rounded), D8(), row + i);
      // A strip boundary inside some pixel's four x taps.
      redo_lanes(hn::Ne(column(hn::Add(x_whole, hn::Set(d, 2)), g), hn::Add(c0, three)), at, i, row, g, cubic_run_grey);
    }
    advance(x_whole, x_fraction, sx_whole, sx_fraction);
    advance(y_whole, y_fraction, sy_whole, sy_fraction);
    advance(t_whole, t_fraction, st_whole, st_fraction);
  }
  cubic_run_grey(g, w, i, last, row);
}

// Y, U, V bytes of n pixels from planar R, G, B (int32 lanes) with 16-bit
// fixed-point coefficients (colour.cpp's rgb_to_yuv): bias + cr*r + cg*g +
// cb*b + 2^15, shifted right 16. The results lie in 16..240, so the demotion
// never saturates.
void YuvOfPlanar(const std::int32_t* r, const std::int32_t* g, const std::int32_t* b, int n,
                 const std::int32_t* coefficients, std::uint8_t* y, std::uint8_t* u, std::uint8_t* v) {
  const D d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  std::uint8_t* outs[3] = {y, u, v};
  int i = 0;
  for (; i + lanes <= n; i += lanes) {
    const V vr = hn::LoadU(d, r + i);
    const V vg = hn::LoadU(d, g + i);
    const V vb = hn::LoadU(d, b + i);
    for (int k = 0; k < 3; ++k) {
      const std::int32_t* c = coefficients + std::ptrdiff_t{4} * k;  // bias, cr, cg, cb
      const V sum = hn::Add(hn::Add(hn::Set(d, c[0]), hn::Mul(hn::Set(d, c[1]), vr)),
                            hn::Add(hn::Mul(hn::Set(d, c[2]), vg), hn::Mul(hn::Set(d, c[3]), vb)));
      hn::StoreU(hn::DemoteTo(D8(), hn::ShiftRight<16>(sum)), D8(), outs[k] + i);
    }
  }
  for (; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const std::int32_t* c = coefficients + std::ptrdiff_t{4} * k;
      outs[k][i] = static_cast<std::uint8_t>((c[0] + c[1] * r[i] + c[2] * g[i] + c[3] * b[i]) >> 16);
    }
  }
}

std::int64_t CompiledTarget() {
  return HWY_TARGET;
}

}  // namespace stfx::kernels::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace stfx::kernels {

HWY_EXPORT(LinearRunGrey);
HWY_EXPORT(CubicRunGrey);
HWY_EXPORT(YuvOfPlanar);
HWY_EXPORT(CompiledTarget);

namespace {

// The lanes carry byte offsets within a frame in 32 bits; larger frames take
// the scalar twin.
bool frame_offsets_fit(const RowGeometry& g) {
  const std::uint64_t frame_bytes =
      static_cast<std::uint64_t>(g.h) * g.row_bytes + static_cast<std::uint64_t>(g.w >> g.shift) * g.strip_bytes;
  return frame_bytes < (std::uint64_t{1} << 31);
}

}  // namespace

void linear_run_grey_simd(const RowGeometry& g, const FixedWalk& w, int first, int last, std::uint8_t* row) {
  if (!frame_offsets_fit(g)) return linear_run_grey(g, w, first, last, row);
  HWY_DYNAMIC_DISPATCH(LinearRunGrey)(g, w, first, last, row);
}

void cubic_run_grey_simd(const RowGeometry& g, const FixedWalk& w, int first, int last, std::uint8_t* row) {
  if (!frame_offsets_fit(g)) return cubic_run_grey(g, w, first, last, row);
  HWY_DYNAMIC_DISPATCH(CubicRunGrey)(g, w, first, last, row);
}

void yuv_of_planar(const std::int32_t* r, const std::int32_t* g, const std::int32_t* b, int n,
                   const std::int32_t* coefficients, std::uint8_t* y, std::uint8_t* u, std::uint8_t* v) {
  HWY_DYNAMIC_DISPATCH(YuvOfPlanar)(r, g, b, n, coefficients, y, u, v);
}

}  // namespace stfx::kernels

namespace stfx {
namespace {

// The target use_portable_kernel_target() pinned (0: none). Highway's own
// pin (SetSupportedTargetsForTest) also hides the other targets from the
// list, so the list is taken unpinned and the pin put back.
std::atomic<std::int64_t> pinned_target{0};

}  // namespace

std::vector<std::string> portable_kernel_targets() {
  hwy::SetSupportedTargetsForTest(0);
  std::vector<std::string> names;
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) names.emplace_back(hwy::TargetName(target));
  hwy::SetSupportedTargetsForTest(pinned_target.load());
  return names;
}

std::string portable_kernel_target() {
  return hwy::TargetName(HWY_DYNAMIC_DISPATCH(kernels::CompiledTarget)());
}

void use_portable_kernel_target(const std::string& target) {
  hwy::SetSupportedTargetsForTest(0);
  pinned_target.store(0);
  if (target.empty()) return;
  for (const std::int64_t t : hwy::SupportedAndGeneratedTargets()) {
    if (target == hwy::TargetName(t)) {
      pinned_target.store(t);
      hwy::SetSupportedTargetsForTest(t);
      return;
    }
  }
}

}  // namespace stfx
#endif
