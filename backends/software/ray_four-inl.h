// The ray caster's four-sample kernels (ray_march.cpp) in Google Highway's
// re-includable per-target form: ray_march.cpp's foreach_target.h includes
// this once per target and the toggled guard lets it through each time.
//
// Four consecutive interior samples of a grey ray at once: their cells, the
// voxel pairs (x0, x0 + 1) they blend, the trilinear blend, the test that
// lets a mode skip them, and their composite table indices. Each lane runs
// the scalar sample's operations in its order (no FMA: ray_march.cpp is built
// with -ffp-contract=off), so every target gives the scalar values bit for
// bit. Highway's vectors live only inside these functions, which take and
// give the march's 16-byte GCC vectors (ray_sampling.h) through memory that
// the compiler keeps in registers: SVE's vectors are sizeless and cannot be
// the members of FourCells or FourPairs.

// NOLINTNEXTLINE(llvm-header-guard): Highway's per-target toggle, not a guard.
#if defined(STFX_SOFTWARE_RAY_FOUR_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef STFX_SOFTWARE_RAY_FOUR_INL_H_
#undef STFX_SOFTWARE_RAY_FOUR_INL_H_
#else
#define STFX_SOFTWARE_RAY_FOUR_INL_H_
#endif

#include <hwy/highway.h>

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>

#include "software/ray_sampling.h"

HWY_BEFORE_NAMESPACE();
namespace stfx::ray::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Up to 4 float / 8 uint16 / 16 byte lanes: all of a FourCells or FourPairs
// member in one vector on every SIMD target (128 bits; a part of the
// register on AVX2, AVX-512 and SVE), one lane at a time on HWY_SCALAR.
using DF = hn::CappedTag<float, 4>;
using DI = hn::RebindToSigned<DF>;
using DU = hn::RebindToUnsigned<DF>;
using DW = hn::Rebind<std::uint16_t, DU>;  // as many 16-bit lanes
using DB = hn::CappedTag<std::uint8_t, 16>;

// Whether Highway's vectors of these tags are not the GCC vectors' 16 bytes
// (SVE's are sizeless, SCALAR's one lane): they then go through memory.
#if HWY_HAVE_SCALABLE || HWY_TARGET == HWY_SCALAR
#define STFX_RAY_VIA_MEMORY 1
constexpr bool kViaMemory = true;
#else
#define STFX_RAY_VIA_MEMORY 0
constexpr bool kViaMemory = false;
#endif

// body(i) for lanes i, i + 1, ... of a 4-lane member, a vector at a time
// (once on every SIMD target).
template <class Body>
HWY_INLINE void by_vectors(Body body) {
  for (std::size_t i = 0; i < 4; i += hn::Lanes(DF())) body(i);
}

// Lanes i, i + 1, ... of a GCC vector as a Highway vector, and back: a
// register move where both are the same 128 bits (x86, NEON), through
// memory elsewhere.
template <class D, class G>
HWY_INLINE hn::Vec<D> lanes_of(D d, const G& g, std::size_t i) {
  if constexpr (kViaMemory) {
    return hn::LoadU(d, reinterpret_cast<const hn::TFromD<D>*>(&g) + i);
  } else {
    (void)d;
    (void)i;
    return std::bit_cast<hn::Vec<D>>(g);
  }
}
template <class D, class G>
HWY_INLINE void set_lanes(D d, hn::Vec<D> v, G& g, std::size_t i) {
  if constexpr (kViaMemory) {
    hn::StoreU(v, d, reinterpret_cast<hn::TFromD<D>*>(&g) + i);
  } else {
    (void)d;
    (void)i;
    g = std::bit_cast<G>(v);
  }
}

// The integer part of non-negative positions below 2^31. Highway's
// ConvertTo() also saturates out-of-range lanes (three more instructions on
// x86, a tenth of the march's time); GCC's vector conversion truncates as
// the scalar cast does (x86: cvttps2dq; arm: fcvtzs).
template <class V>
HWY_INLINE hn::Vec<DI> truncate(V p) {
#if STFX_RAY_VIA_MEMORY
  return hn::ConvertTo(DI(), p);
#else
  return std::bit_cast<hn::Vec<DI>>(__builtin_convertvector(std::bit_cast<Floats4>(p), Ints4));
#endif
}

// The cells of samples k .. k + 3 (lane i: Track::at(a, k + i) and the
// interior cell's truncation; positions are >= 0 there).
HWY_INLINE FourCells four_cells(const Track& tr, int k) {
  const DF df;
  const DI di;
  FourCells c;
  by_vectors([&](std::size_t i) HWY_ATTR {
    const auto kf = hn::ConvertTo(df, hn::Iota(di, static_cast<std::int32_t>(k) + static_cast<std::int32_t>(i)));
    const auto axis = [&](std::size_t a, Ints4& corner, Floats4& fraction) HWY_ATTR {
      const auto p = hn::Add(hn::Set(df, tr.base[a]), hn::Mul(kf, hn::Set(df, tr.delta[a])));
      const auto whole = truncate(p);
      set_lanes(di, whole, corner, i);
      set_lanes(df, hn::Sub(p, hn::ConvertTo(df, whole)), fraction, i);
    };
    axis(0, c.x, c.fx);
    axis(1, c.y, c.fy);
    axis(2, c.t, c.ft);
  });
  return c;
}

// The voxel pairs (x0, x0 + 1) of four interior cells: lanes 0..3 of y0
// hold the cells' rows y0 in frame t0, lanes 4..7 in frame t0 + 1; y1 the
// rows y1 (a frame under 2 GiB: 32-bit offsets). Every voxel a cell's
// trilinear sample blends is one of these bytes.
HWY_INLINE FourPairs load_four(const Grid& g, const FourCells& c) {
  const auto row = static_cast<std::ptrdiff_t>(g.row);
  const std::uint8_t* cell[8];  // the cells' rows y0 in frame t0, then in frame t0 + 1
  if (g.pitch != 0) {
    // Evenly spaced frames: every address is an offset from frames[0], and
    // no frame pointer is read.
    const DI di;
    alignas(16) std::uint32_t offsets[4];
    by_vectors([&](std::size_t i) HWY_ATTR {
      const auto offset = hn::Add(hn::Add(hn::Mul(lanes_of(di, c.t, i), hn::Set(di, g.pitch)),
                                          hn::Mul(lanes_of(di, c.y, i), hn::Set(di, static_cast<std::int32_t>(g.row)))),
                                  lanes_of(di, c.x, i));
      hn::StoreU(hn::BitCast(DU(), offset), DU(), offsets + i);
    });
    for (int i = 0; i < 4; ++i) {
      cell[i] = g.frames[0] + offsets[i];
      cell[i + 4] = cell[i] + g.pitch;
    }
  } else {
    for (int i = 0; i < 4; ++i) {
      const auto offset = static_cast<std::ptrdiff_t>(c.y[i]) * row + c.x[i];
      cell[i] = g.frames[c.t[i]] + offset;
      cell[i + 4] = g.frames[c.t[i] + 1] + offset;
    }
  }
  FourPairs p;
#if STFX_RAY_VIA_MEMORY
  std::uint16_t words[2][8];
  for (int i = 0; i < 8; ++i) {
    words[0][i] = voxel_pair(cell[i]);
    words[1][i] = voxel_pair(cell[i] + row);
  }
  std::memcpy(&p.y0, words[0], sizeof p.y0);
  std::memcpy(&p.y1, words[1], sizeof p.y1);
#else
  // One 16-bit load into a lane each (x86: pinsrw from memory; NEON: a
  // load to a lane): the fewest instructions that gather the pairs without
  // reading past them.
  const hn::FixedTag<std::uint16_t, 8> dw;
  auto y0 = hn::Zero(dw);
  auto y1 = hn::Zero(dw);
  [&]<int... kLane>(std::integer_sequence<int, kLane...>) HWY_ATTR {
    ((y0 = hn::InsertLane(y0, kLane, voxel_pair(cell[kLane]))), ...);
    ((y1 = hn::InsertLane(y1, kLane, voxel_pair(cell[kLane] + row))), ...);
  }
  (std::make_integer_sequence<int, 8>{});
  set_lanes(dw, y0, p.y0, 0);
  set_lanes(dw, y1, p.y1, 0);
#endif
  return p;
}

// The pairs of frame t0 (`frame` 0) or t0 + 1 in lanes i, i + 1, ...,
// widened to 32 bits.
HWY_INLINE hn::Vec<DU> pairs_of(const Bytes16& pairs, std::size_t frame, std::size_t i) {
#if STFX_RAY_VIA_MEMORY
  std::uint16_t words[8];
  std::memcpy(words, &pairs, sizeof words);
  return hn::PromoteTo(DU(), hn::LoadU(DW(), words + 4 * frame + i));
#else
  (void)i;
  const hn::FixedTag<std::uint16_t, 8> dw;
  const hn::Half<decltype(dw)> half;
  const auto all = lanes_of(dw, pairs, 0);
  return hn::PromoteTo(DU(), frame == 0 ? hn::LowerHalf(half, all) : hn::UpperHalf(half, all));
#endif
}

// sample_grey_interior() of four cells from their pairs, each lane the
// scalar value bit for bit: x within each row, then y, then t. On 256-bit
// targets both frames' rows run side by side in one vector of 8 lanes.
HWY_INLINE Floats4 blend_four(const FourPairs& p, const FourCells& c) {
  const DF df;
  Floats4 out;
#if !STFX_RAY_VIA_MEMORY && HWY_MAX_BYTES >= 32
  const hn::FixedTag<float, 8> d8;
  const hn::RebindToUnsigned<decltype(d8)> du8;
  const hn::RebindToSigned<decltype(d8)> di8;
  const hn::FixedTag<std::uint16_t, 8> dw;
  const auto twice = [&](const Floats4& v) HWY_ATTR {
    const auto four = lanes_of(df, v, 0);
    return hn::Combine(d8, four, four);
  };
  const auto fx = twice(c.fx);
  // Rows `pairs` of frames t0 | t0 + 1, filtered along x.
  const auto rows = [&](const Bytes16& pairs) HWY_ATTR {
    const auto both = hn::PromoteTo(du8, lanes_of(dw, pairs, 0));
    const auto a = hn::ConvertTo(d8, hn::BitCast(di8, hn::And(both, hn::Set(du8, 255))));
    const auto b = hn::ConvertTo(d8, hn::BitCast(di8, hn::ShiftRight<8>(both)));
    return hn::Add(a, hn::Mul(hn::Sub(b, a), fx));
  };
  const auto near = rows(p.y0);
  const auto frames = hn::Add(near, hn::Mul(hn::Sub(rows(p.y1), near), twice(c.fy)));
  const hn::Half<decltype(d8)> half;
  const auto f0 = hn::LowerHalf(half, frames);
  set_lanes(df, hn::Add(f0, hn::Mul(hn::Sub(hn::UpperHalf(half, frames), f0), lanes_of(df, c.ft, 0))), out, 0);
#else
  const DU du;
  by_vectors([&](std::size_t i) HWY_ATTR {
    const auto fx = lanes_of(df, c.fx, i);
    const auto fy = lanes_of(df, c.fy, i);
    // Row `pairs` of frame t0 (`frame` 0) or t0 + 1, filtered along x.
    const auto row = [&](const Bytes16& pairs, std::size_t frame) HWY_ATTR {
      const auto both = pairs_of(pairs, frame, i);
      const auto a = hn::ConvertTo(df, hn::BitCast(DI(), hn::And(both, hn::Set(du, 255))));
      const auto b = hn::ConvertTo(df, hn::BitCast(DI(), hn::ShiftRight<8>(both)));
      return hn::Add(a, hn::Mul(hn::Sub(b, a), fx));
    };
    const auto frame = [&](std::size_t t) HWY_ATTR {
      const auto near = row(p.y0, t);
      return hn::Add(near, hn::Mul(hn::Sub(row(p.y1, t), near), fy));
    };
    const auto f0 = frame(0);
    set_lanes(df, hn::Add(f0, hn::Mul(hn::Sub(frame(1), f0), lanes_of(df, c.ft, i))), out, i);
  });
#endif
  return out;
}

// Whether every voxel of the pairs is at most `limit` (kMax) or at least it:
// then so is every trilinear sample of them (each lerp stays between its two
// ends, in float too: (b - a) * f with f in [0, 1) rounds to no more than
// b - a, and the sum then to no more than b).
template <bool kMax>
HWY_INLINE bool all_within(const FourPairs& p, int limit) {
  if (kMax ? limit < 0 : limit > 255) return false;
  const DB db;
  const auto bound = hn::Set(db, static_cast<std::uint8_t>(limit));
  for (std::size_t i = 0; i < 16; i += hn::Lanes(db)) {
    const auto y0 = lanes_of(db, p.y0, i);
    const auto y1 = lanes_of(db, p.y1, i);
    // v <= bound exactly where max(v, bound) == bound (>= for min).
    const auto extreme = kMax ? hn::Max(hn::Max(y0, y1), bound) : hn::Min(hn::Min(y0, y1), bound);
    if (!hn::AllTrue(db, hn::Eq(extreme, bound))) return false;
  }
  return true;
}

// The composite tables' index of four luminances (trilinear blends of
// bytes: in [0, 255]): rounded to the nearest, ties to even (as lrint in the
// default rounding), clamped to a byte. Adding 1.5 * 2^23 leaves the
// rounded value in the low bits of the sum (exact for |lum| < 2^22, in the
// float add's own rounding to nearest even), without NearestInt()'s
// saturation.
HWY_INLINE Ints4 lut_indices(const Floats4& lums) {
  const DF df;
  const DI di;
  constexpr float kMagic = 12582912.0f;  // 1.5 * 2^23
  Ints4 out;
  by_vectors([&](std::size_t i) HWY_ATTR {
    const auto sum = hn::Add(lanes_of(df, lums, i), hn::Set(df, kMagic));
    const auto rounded = hn::Sub(hn::BitCast(di, sum), hn::BitCast(di, hn::Set(df, kMagic)));
    set_lanes(di, hn::Min(hn::Max(rounded, hn::Zero(di)), hn::Set(di, 255)), out, i);
  });
  return out;
}

// The same for one luminance.
HWY_INLINE int lut_index(float lum) {
  const DI di;
  const auto rounded = hn::NearestInt(hn::Set(DF(), lum));
  return hn::GetLane(hn::Min(hn::Max(rounded, hn::Zero(di)), hn::Set(di, 255)));
}

#undef STFX_RAY_VIA_MEMORY

}  // namespace stfx::ray::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // STFX_SOFTWARE_RAY_FOUR_INL_H_ toggle
