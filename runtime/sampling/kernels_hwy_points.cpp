// Portable SIMD kernels (Google Highway) for surfaces: nearest and linear at
// points given one by one (geometry/surface_grid.h's 16.16 fixed point),
// not along a walk. A vector of lanes is that many consecutive points; the
// taps and the integer blend are the walk kernels' (kernels_hwy.cpp), so
// each point's bytes are those of the scalar twin (kernels_fixed.h) at that
// point on every target.
#include <cstdint>
#include <cstring>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sampling/kernels_hwy_points.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "sampling/kernels_hwy-inl.h"
#include "sampling/kernels_hwy.h"

HWY_BEFORE_NAMESPACE();
namespace stfx::kernels::HWY_NAMESPACE {

// Point k as the walk kernels' 32.32 position, standing still.
HWY_INLINE FixedWalk point_walk(const PointRun& p, int k) {
  return {std::int64_t{p.x[k]} << 16, std::int64_t{p.y[k]} << 16, std::int64_t{p.t[k]} << 16, 0, 0, 0};
}

template <int C>
HWY_INLINE void linear_points_twin(const RowGeometry& g, const PointRun& p, int from, int to, std::uint8_t* out) {
  for (int k = from; k < to; ++k) linear_run_fixed<C>(g, point_walk(p, k), k, k, out);
}
template <int C>
HWY_INLINE void nearest_points_twin(const RowGeometry& g, const PointRun& p, int from, int to, std::uint8_t* out) {
  for (int k = from; k < to; ++k) nearest_run_fixed<C>(g, point_walk(p, k), k, k, out);
}

#if HWY_TARGET == HWY_SCALAR
template <int C>
void LinearPoints(const RowGeometry& g, const PointRun& p, std::uint8_t* out) {
  linear_points_twin<C>(g, p, 0, p.n, out);
}
template <int C>
void NearestPoints(const RowGeometry& g, const PointRun& p, std::uint8_t* out) {
  nearest_points_twin<C>(g, p, 0, p.n, out);
}
#else

// Lanes' 16.16 coordinates as the walk's whole part and 32 fraction bits.
HWY_INLINE void split(const std::int32_t* at, V& whole, VU& fraction) {
  const V v = hn::LoadU(D(), at);
  whole = hn::ShiftRight<16>(v);
  fraction = hn::ShiftLeft<16>(hn::BitCast(DU(), v));
}

template <int C>
void LinearPoints(const RowGeometry& g, const PointRun& p, std::uint8_t* out) {
  const D d;
  const int n = static_cast<int>(hn::Lanes(d));
  if (n > kMaxLanes || n < 4) {
    linear_points_twin<C>(g, p, 0, p.n, out);
    return;
  }
  const V row_bytes = hn::Set(d, static_cast<std::int32_t>(g.row_bytes));
  const V last_row = hn::Set(d, g.h - 1);
  const V last_frame = hn::Set(d, g.d - 1);
  const V one = hn::Set(d, 1);
  constexpr bool kOneWord = 2 * C <= 4;
  TapSource source(g);
  int k = 0;
  for (; k + n <= p.n; k += n) {
    V x_whole, y_whole, t_whole;
    VU x_fraction, y_fraction, t_fraction;
    split(p.x + k, x_whole, x_fraction);
    split(p.y + k, y_whole, y_fraction);
    split(p.t + k, t_whole, t_fraction);
    const V wx = x_weight(x_fraction);
    V c0, c1, a0, a1, b0, b1, c0w, c1w, e0, e1;
    linear_taps<C>(g, source, x_whole, y_whole, t_whole, c0, c1, a0, a1, b0, b1, c0w, c1w, e0, e1);
    const V wy = weight15(y_fraction);
    const V wt = weight15(t_fraction);
    const V packed = blend_linear<C>(a0, a1, b0, b1, c0w, c1w, e0, e1, wx, wy, wt);
    store_pixels<C>(packed, out + static_cast<std::size_t>(k) * C);
    if constexpr (kOneWord) {
      // Taps straddling two strips: their word held the wrong right tap.
      const auto redo = hn::Ne(c1, hn::Add(c0, hn::Set(d, C)));
      if (!hn::AllFalse(d, redo)) {
        HWY_ALIGN std::int32_t lanes[kMaxLanes];
        hn::Store(hn::VecFromMask(d, redo), d, lanes);
        for (int lane = 0; lane < n; ++lane) {
          if (lanes[lane] != 0) linear_points_twin<C>(g, p, k + lane, k + lane + 1, out);
        }
      }
    }
  }
  linear_points_twin<C>(g, p, k, p.n, out);
}

template <int C>
void NearestPoints(const RowGeometry& g, const PointRun& p, std::uint8_t* out) {
  const D d;
  const int n = static_cast<int>(hn::Lanes(d));
  if (n > kMaxLanes || n < 4) {
    nearest_points_twin<C>(g, p, 0, p.n, out);
    return;
  }
  const V row_bytes = hn::Set(d, static_cast<std::int32_t>(g.row_bytes));
  const V zero = hn::Zero(d);
  const V half = hn::Set(d, 1 << 15);
  const V last_column = hn::Set(d, g.w - 1);
  const V last_row = hn::Set(d, g.h - 1);
  const V last_frame = hn::Set(d, g.d - 1);
  TapSource source(g);
  int k = 0;
  for (; k + n <= p.n; k += n) {
    // floor(p + 0.5), clamped: the twin's rounding.
    const auto index = [&](const std::int32_t* at, V last) HWY_ATTR __attribute__((always_inline)) {
      return hn::Min(hn::Max(hn::ShiftRight<16>(hn::Add(hn::LoadU(d, at), half)), zero), last);
    };
    const V x = index(p.x + k, last_column);
    const V y = index(p.y + k, last_row);
    const V t = index(p.t + k, last_frame);
    V frame_offset = zero;
    if (source.gather) {
      frame_offset = source.frame_offset(t);
    } else {
      hn::Store(t, d, source.frame[0]);
    }
    const V word = source.word(0, frame_offset, hn::Add(hn::Mul(y, row_bytes), column<C>(x, g)));
    store_pixels<C>(word, out + static_cast<std::size_t>(k) * C);
  }
  nearest_points_twin<C>(g, p, k, p.n, out);
}
#endif

HWY_INLINE std::uint8_t point_class(const PointBoxes& b, std::int32_t x, std::int32_t y, std::int32_t t) {
  const int kernel = static_cast<int>((x >= b.kernel_lo[0]) & (x <= b.kernel_hi[0]) & (y >= b.kernel_lo[1]) &
                                      (y <= b.kernel_hi[1]) & (t >= b.kernel_lo[2]) & (t <= b.kernel_hi[2]));
  const int volume = static_cast<int>((x >= b.volume_lo[0]) & (x <= b.volume_hi[0]) & (y >= b.volume_lo[1]) &
                                      (y <= b.volume_hi[1]) & (t >= b.volume_lo[2]) & (t <= b.volume_hi[2]));
  return static_cast<std::uint8_t>(kernel + volume);
}

void ClassifyPoints(const PointRun& p, const PointBoxes& b, std::uint8_t* out) {
  const D d;
  const hn::Rebind<std::uint8_t, D> d8;
  const int n = static_cast<int>(hn::Lanes(d));
  // Inside [lo, hi] as lo - 1 < v < hi + 1 (the bounds are far from the
  // int32 limits); each box's test counts 1.
  const auto inside = [&](const V& v, std::int32_t lo, std::int32_t hi) HWY_ATTR __attribute__((always_inline)) {
    return hn::And(hn::Gt(v, hn::Set(d, lo - 1)), hn::Lt(v, hn::Set(d, hi + 1)));
  };
  const V one = hn::Set(d, 1);
  // Local pointers: the byte stores cannot then be taken to move them.
  const std::int32_t* __restrict xs = p.x;
  const std::int32_t* __restrict ys = p.y;
  const std::int32_t* __restrict ts = p.t;
  std::uint8_t* __restrict classes = out;
  int k = 0;
  for (; k + n <= p.n; k += n) {
    const V x = hn::LoadU(d, xs + k);
    const V y = hn::LoadU(d, ys + k);
    const V t = hn::LoadU(d, ts + k);
    const auto kernel =
        hn::And(hn::And(inside(x, b.kernel_lo[0], b.kernel_hi[0]), inside(y, b.kernel_lo[1], b.kernel_hi[1])),
                inside(t, b.kernel_lo[2], b.kernel_hi[2]));
    const auto volume =
        hn::And(hn::And(inside(x, b.volume_lo[0], b.volume_hi[0]), inside(y, b.volume_lo[1], b.volume_hi[1])),
                inside(t, b.volume_lo[2], b.volume_hi[2]));
    const V value = hn::Add(hn::IfThenElseZero(kernel, one), hn::IfThenElseZero(volume, one));
    hn::StoreU(hn::DemoteTo(d8, value), d8, classes + k);
  }
  for (; k < p.n; ++k) out[k] = point_class(b, p.x[k], p.y[k], p.t[k]);
}

// One plain function per kernel and channel count (HWY_EXPORT takes those).
// (The argument is pasted into names: it cannot be parenthesised.)
// NOLINTBEGIN(bugprone-macro-parentheses)
#define STFX_POINTS_PER_CHANNELS(kernel)                                       \
  void kernel##1(const RowGeometry& g, const PointRun& p, std::uint8_t* out) { \
    kernel<1>(g, p, out);                                                      \
  }                                                                            \
  void kernel##2(const RowGeometry& g, const PointRun& p, std::uint8_t* out) { \
    kernel<2>(g, p, out);                                                      \
  }                                                                            \
  void kernel##3(const RowGeometry& g, const PointRun& p, std::uint8_t* out) { \
    kernel<3>(g, p, out);                                                      \
  }                                                                            \
  void kernel##4(const RowGeometry& g, const PointRun& p, std::uint8_t* out) { \
    kernel<4>(g, p, out);                                                      \
  }
// NOLINTEND(bugprone-macro-parentheses)
STFX_POINTS_PER_CHANNELS(LinearPoints)
STFX_POINTS_PER_CHANNELS(NearestPoints)

}  // namespace stfx::kernels::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace stfx::kernels {
namespace {

// Frames over 2 GiB (offsets beyond 32 bits): the scalar twins.
template <int C>
void twins(const RowGeometry& g, const PointRun& p, std::uint8_t* out, bool linear) {
  for (int k = 0; k < p.n; ++k) {
    const FixedWalk w{std::int64_t{p.x[k]} << 16, std::int64_t{p.y[k]} << 16, std::int64_t{p.t[k]} << 16, 0, 0, 0};
    if (linear) {
      linear_run_fixed<C>(g, w, k, k, out);
    } else {
      nearest_run_fixed<C>(g, w, k, k, out);
    }
  }
}

void twins_for(int channels, const RowGeometry& g, const PointRun& p, std::uint8_t* out, bool linear) {
  switch (channels) {
    case 1:
      return twins<1>(g, p, out, linear);
    case 2:
      return twins<2>(g, p, out, linear);
    case 3:
      return twins<3>(g, p, out, linear);
    default:
      return twins<4>(g, p, out, linear);
  }
}

}  // namespace

HWY_EXPORT(LinearPoints1);
HWY_EXPORT(LinearPoints2);
HWY_EXPORT(LinearPoints3);
HWY_EXPORT(LinearPoints4);
HWY_EXPORT(NearestPoints1);
HWY_EXPORT(NearestPoints2);
HWY_EXPORT(NearestPoints3);
HWY_EXPORT(NearestPoints4);
HWY_EXPORT(ClassifyPoints);

void classify_points(const PointRun& points, const PointBoxes& boxes, std::uint8_t* out) {
  HWY_DYNAMIC_DISPATCH(ClassifyPoints)(points, boxes, out);
}

void linear_points_simd(int channels, const RowGeometry& g, const PointRun& points, std::uint8_t* out) {
  if (!frame_offsets_fit(g)) return twins_for(channels, g, points, out, true);
  switch (channels) {
    case 1:
      return HWY_DYNAMIC_DISPATCH(LinearPoints1)(g, points, out);
    case 2:
      return HWY_DYNAMIC_DISPATCH(LinearPoints2)(g, points, out);
    case 3:
      return HWY_DYNAMIC_DISPATCH(LinearPoints3)(g, points, out);
    default:
      return HWY_DYNAMIC_DISPATCH(LinearPoints4)(g, points, out);
  }
}

void nearest_points_simd(int channels, const RowGeometry& g, const PointRun& points, std::uint8_t* out) {
  if (!frame_offsets_fit(g)) return twins_for(channels, g, points, out, false);
  switch (channels) {
    case 1:
      return HWY_DYNAMIC_DISPATCH(NearestPoints1)(g, points, out);
    case 2:
      return HWY_DYNAMIC_DISPATCH(NearestPoints2)(g, points, out);
    case 3:
      return HWY_DYNAMIC_DISPATCH(NearestPoints3)(g, points, out);
    default:
      return HWY_DYNAMIC_DISPATCH(NearestPoints4)(g, points, out);
  }
}

}  // namespace stfx::kernels
#endif
