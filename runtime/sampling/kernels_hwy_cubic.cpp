// The portable cubic kernel (Google Highway), for 1 to 4 channels: see
// kernels_hwy.cpp and kernels_hwy-inl.h. Compiled with -ffp-contract=off
// (runtime/CMakeLists.txt), so every target gives the scalar twin's bytes.
#include <algorithm>
#include <cstdint>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sampling/kernels_hwy_cubic.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
// foreach_target.h re-includes this file once per target, before highway.h.
#include <hwy/highway.h>

#include "sampling/kernels_hwy-inl.h"
#include "sampling/kernels_hwy.h"

HWY_BEFORE_NAMESPACE();
namespace stfx::kernels::HWY_NAMESPACE {

#if HWY_TARGET == HWY_SCALAR
// One lane a vector: the scalar twin is the kernel.
template <int C>
void CubicRun(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  cubic_run_fixed<C>(g, w, first, last, row);
}
template <int C>
void CubicAlongX(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  cubic_run_fixed<C>(g, w, first, last, row);
}
#else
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

// A grey vector's cubic footprint where every lane lies in row y of frame t
// (the same in every lane) and its taps x - 1 .. x + 2 within 19 bytes of
// the leftmost lane's first tap, in one strip: `first` is then that tap's
// offset in each footprint row, and each lane's word of four taps is bytes
// rel .. rel + 3 of the row from it (rel: the lane's column from the
// leftmost), taken from one of two 16-byte windows (at 0 and 4) by a byte
// shuffle instead of a gather; `frame` is the footprint's first frame (t -
// 1); `index` and `near` (rel <= 12: the first
// window) say which bytes (the lanes of the window not chosen may index
// past it or below 0, whose bytes are 0 or unspecified and unused). False
// where the lanes are not so placed.
HWY_INLINE bool grey_cubic_windows(const RowGeometry& g, V x, V y, V t, int& frame, std::size_t& first, V& index,
                                   hn::Mask<D>& near) {
  const D d;
  int row = 0, lowest = 0;
  V rel = hn::Zero(d);
  if (!in_one_row(x, y, t, frame, row, lowest, rel)) return false;
  --frame;
  const int column = lowest - 1;  // the leftmost lane's first tap
  if ((column & g.mask) > g.mask - 19) return false;
  first = static_cast<std::size_t>(row - 1) * g.row_bytes + column_offset(g, column, 1);
  near = hn::Lt(rel, hn::Set(d, 13));
  // Bytes rel, rel + 1, rel + 2, rel + 3 of the first window (the second's are 4 less).
  index = hn::Add(hn::Mul(rel, hn::Set(d, 0x01010101)), hn::Set(d, 0x03020100));
  return true;
}

// Cubic for C channels (cubic_run_fixed), a vector of pixels at a time where
// the frames are evenly spaced within 2 GiB (an offline volume): the four x
// taps of a row are one gathered word for grey, else one word per tap (two
// for two channels); pixels whose one-word taps straddle two strips are
// redone by the scalar twin, as is everything on a ring, so the bytes are
// the same. Per channel, each frame's rows and then the frames are summed
// in the twin's pairs (through `sums`: vectors cannot be array elements).
template <int C>
void CubicRun(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  const D d;
  const DF df;
  const int n = static_cast<int>(hn::Lanes(d));
  if (n > kMaxLanes || n < 4 || !gathers_from_first_frame(g)) {
    cubic_run_fixed<C>(g, w, first, last, row);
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
  const auto* base = reinterpret_cast<const std::int32_t*>(g.frames[0]);
  const Lookahead ahead(w, 4 * n);
  // Words per row: grey one (4 taps), two channels two (2 taps each), else four.
  constexpr int kWords = C == 1 ? 1 : (C == 2 ? 2 : 4);
  constexpr int kTapsPerWord = 4 / kWords;
  HWY_ALIGN float rows[4][4][kMaxLanes];    // [channel][row]
  HWY_ALIGN float planes[4][4][kMaxLanes];  // [channel][frame]
  for (; i + n - 1 <= last; i += n) {
    const FixedWalk at = w;
    prefetch_block<C>(g, ahead, w, n, true);
    V wx0, wx1, wx2, wx3;
    cubic_weights_fixed_lanes(fraction24(x_fraction), wx0, wx1, wx2, wx3);
    VF wy0, wy1, wy2, wy3, wt0, wt1, wt2, wt3;
    cubic_weights_lanes(fraction24(y_fraction), wy0, wy1, wy2, wy3);
    cubic_weights_lanes(fraction24(t_fraction), wt0, wt1, wt2, wt3);
    const V c0 = column<C>(hn::Sub(x_whole, one), g);
    const V c1 = kWords == 4 ? column<C>(x_whole, g) : c0;
    const V c2 = kWords >= 2 ? column<C>(hn::Add(x_whole, one), g) : c0;
    const V c3 = kWords == 4 ? column<C>(hn::Add(x_whole, hn::Set(d, 2)), g) : c0;
    // Row iy - 1 of frame it - 1: the footprint's first row.
    const V corner = hn::Add(hn::Mul(hn::Sub(t_whole, one), pitch), hn::Mul(hn::Sub(y_whole, one), row_bytes));
    bool windowed = false;
    int window_frame = 0;
    std::size_t window_first = 0;
    V window_index = one;
    auto window_near = hn::Eq(one, one);
    if constexpr (C == 1) {
      windowed =
          grey_cubic_windows(g, x_whole, y_whole, t_whole, window_frame, window_first, window_index, window_near);
    }
    for (int k = 0; k < 4; ++k) {
      const VF wt = k == 0 ? wt0 : (k == 1 ? wt1 : (k == 2 ? wt2 : wt3));
      for (int r = 0; r < 4; ++r) {
        const VF wy = r == 0 ? wy0 : (r == 1 ? wy1 : (r == 2 ? wy2 : wy3));
        const V start = hn::Add(corner, hn::Add(hn::Mul(hn::Set(d, k), pitch), hn::Mul(hn::Set(d, r), row_bytes)));
        V word0;
        if (windowed) {
          const hn::Repartition<std::uint8_t, D> d8;
          const std::uint8_t* p = g.frames[window_frame + k] + window_first + static_cast<std::size_t>(r) * g.row_bytes;
          const auto from = [&](const std::uint8_t* at, V index) __attribute__((always_inline)) {
            return hn::BitCast(d, hn::TableLookupBytesOr0(hn::LoadDup128(d8, at), hn::BitCast(d8, index)));
          };
          word0 = hn::IfThenElse(window_near, from(p, window_index),
                                 from(p + 4, hn::Sub(window_index, hn::Set(d, 0x04040404))));
        } else {
          word0 = hn::GatherOffset(d, base, hn::Add(start, c0));
        }
        const V word1 = kWords == 4 ? hn::GatherOffset(d, base, hn::Add(start, c1)) : word0;
        const V word2 = kWords >= 2 ? hn::GatherOffset(d, base, hn::Add(start, c2)) : word0;
        const V word3 = kWords == 4 ? hn::GatherOffset(d, base, hn::Add(start, c3)) : word0;
        for (int c = 0; c < C; ++c) {
          // Tap m's byte of channel c: one word holds 4 / kWords taps of C bytes.
          V t0 = byte_of(word0, c), t1, t2, t3;
          if constexpr (kWords == 1) {
            t1 = byte_of(word0, 1);
            t2 = byte_of(word0, 2);
            t3 = byte_of(word0, 3);
          } else if constexpr (kWords == 2) {
            t1 = byte_of(word0, C + c);
            t2 = byte_of(word2, c);
            t3 = byte_of(word2, C + c);
          } else {
            t1 = byte_of(word1, c);
            t2 = byte_of(word2, c);
            t3 = byte_of(word3, c);
          }
          const V sum =
              hn::Add(hn::Add(hn::Mul(t0, wx0), hn::Mul(t1, wx1)), hn::Add(hn::Mul(t2, wx2), hn::Mul(t3, wx3)));
          hn::Store(hn::Mul(hn::ConvertTo(df, sum), wy), df, rows[c][r]);
        }
      }
      for (int c = 0; c < C; ++c) {
        const auto at_row = [&](int r) __attribute__((always_inline)) {
          return hn::Load(df, rows[c][r]);
        };
        hn::Store(hn::Mul(hn::Add(hn::Add(at_row(0), at_row(1)), hn::Add(at_row(2), at_row(3))), wt), df, planes[c][k]);
      }
    }
    V packed = hn::Zero(d);
    for (int c = 0; c < C; ++c) {
      const auto at_frame = [&](int k) __attribute__((always_inline)) {
        return hn::Load(df, planes[c][k]);
      };
      const VF sum = hn::Add(hn::Add(at_frame(0), at_frame(1)), hn::Add(at_frame(2), at_frame(3)));
      const VF value = hn::Min(hn::Max(hn::Mul(sum, hn::Set(df, kWeightScale)), hn::Zero(df)), hn::Set(df, 255.f));
      const V rounded = hn::ConvertTo(d, hn::Add(value, hn::Set(df, 0.5f)));
      packed = c == 0 ? rounded : hn::Or(packed, hn::ShiftLeftSame(rounded, 8 * c));
    }
    store_pixels<C>(packed, row + static_cast<std::size_t>(i) * C);
    if constexpr (kWords < 4) {
      // A strip boundary inside some pixel's one-word taps.
      const V span = hn::Set(d, (kTapsPerWord - 1) * C);
      const V far_tap = column<C>(hn::Add(x_whole, hn::Set(d, kWords == 1 ? 2 : 0)), g);
      auto straddle = hn::Ne(far_tap, hn::Add(c0, span));
      if constexpr (kWords == 2) {
        straddle = hn::Or(straddle, hn::Ne(column<C>(hn::Add(x_whole, hn::Set(d, 2)), g), hn::Add(c2, span)));
      }
      if (!windowed) redo_lanes(straddle, at, i, row, g, cubic_run_fixed<C>);
    }
    advance(x_whole, x_fraction, sx_whole, sx_fraction);
    advance(y_whole, y_fraction, sy_whole, sy_fraction);
    advance(t_whole, t_fraction, st_whole, st_fraction);
  }
  cubic_run_fixed<C>(g, w, i, last, row);
}

// Cubic where the walk steps exactly one voxel along x (see LinearAlongX in
// kernels_hwy.cpp): the weights are the row's, the taps consecutive bytes of
// sixteen tap rows, each byte as the scalar twin computes its channel.
// Pixels whose four x taps span two strips, and strips narrower than a
// vector, go through the twin. The loads read at most 2C bytes past a
// strip's row (and C before it): inside the volume or its tail padding.
template <int C>
void CubicAlongX(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  const D d;
  const DF df;
  const D8 d8;
  const CubicWeights weights = cubic_weights_at(w);  // every pixel's: the walk moves along x only
  const int* wx = weights.x;
  const float* wy = weights.y;
  const float* wt = weights.t;
  const V wx0 = hn::Set(d, wx[0]);
  const V wx1 = hn::Set(d, wx[1]);
  const V wx2 = hn::Set(d, wx[2]);
  const V wx3 = hn::Set(d, wx[3]);
  const std::size_t first_row = static_cast<std::size_t>(whole(w.y) - 1) * g.row_bytes;
  const std::uint8_t* const* frames = g.frames + (whole(w.t) - 1);
  const auto tap = [&](const std::uint8_t* p) __attribute__((always_inline)) {
    return hn::PromoteTo(d, hn::LoadU(d8, p));
  };
  const auto twin = [&](int from, int to) { twin_pixels(cubic_run_fixed<C>, g, w, first, from, to, row); };
  // Taps x - 1 .. x + 2 of a pixel at byte `at` of a row of the first frame.
  // (The lambdas are forced inline: GCC left them calls on the AVX2 target,
  // passing every vector through memory, 4x slower.)
  const auto block = [&](std::size_t at_x, std::uint8_t * out) __attribute__((always_inline)) {
    const std::size_t at = first_row + at_x - C;
    const auto plane = [&](const std::uint8_t* frame, float weight) __attribute__((always_inline)) {
      const auto row_sum = [&](int r) __attribute__((always_inline)) {
        const std::uint8_t* p = frame + at + static_cast<std::size_t>(r) * g.row_bytes;
        constexpr std::ptrdiff_t kTap = C;  // bytes from one x tap to the next
        const V sum = hn::Add(hn::Add(hn::Mul(tap(p), wx0), hn::Mul(tap(p + kTap), wx1)),
                              hn::Add(hn::Mul(tap(p + 2 * kTap), wx2), hn::Mul(tap(p + 3 * kTap), wx3)));
        return hn::Mul(hn::ConvertTo(df, sum), hn::Set(df, wy[r]));
      };
      return hn::Mul(hn::Add(hn::Add(row_sum(0), row_sum(1)), hn::Add(row_sum(2), row_sum(3))), hn::Set(df, weight));
    };
    const VF sum = hn::Add(hn::Add(plane(frames[0], wt[0]), plane(frames[1], wt[1])),
                           hn::Add(plane(frames[2], wt[2]), plane(frames[3], wt[3])));
    const VF value = hn::Min(hn::Max(hn::Mul(sum, hn::Set(df, kWeightScale)), hn::Zero(df)), hn::Set(df, 255.f));
    hn::StoreU(hn::DemoteTo(d8, hn::ConvertTo(d, hn::Add(value, hn::Set(df, 0.5f)))), d8, out);
  };
  // Tap x - 1 of a strip's first column, and x + 1, x + 2 of its last two,
  // lie in the neighbouring strip.
  const auto edges = [&](int i, int end, int x) {
    if ((x & g.mask) == 0) twin(i, i);
    const int x_end = x + (end - i);
    if ((x_end & g.mask) == g.mask) twin(std::max(i, end - 1), end);
    if (((x_end + 1) & g.mask) == g.mask) twin(end, end);
  };
  along_x_strips<C>(g, w, first, last, row, static_cast<int>(hn::Lanes(D())), twin, block, edges);
}

#endif  // HWY_TARGET == HWY_SCALAR

STFX_PER_CHANNELS(CubicRun)
STFX_PER_CHANNELS(CubicAlongX)

}  // namespace stfx::kernels::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace stfx::kernels {

// HWY_EXPORT takes plain functions: one per kernel and channel count.
#define STFX_EXPORT_CHANNELS(kernel) \
  HWY_EXPORT(kernel##1);             \
  HWY_EXPORT(kernel##2);             \
  HWY_EXPORT(kernel##3);             \
  HWY_EXPORT(kernel##4)
STFX_EXPORT_CHANNELS(CubicRun);
STFX_EXPORT_CHANNELS(CubicAlongX);

// Frames over 2 GiB (offsets beyond 32 bits) take the scalar twins.
void cubic_run_simd(int channels, const RowGeometry& g, const FixedWalk& w, int first, int last, std::uint8_t* row) {
  static constexpr ChannelKernel kTwins[] = {cubic_run_fixed<1>, cubic_run_fixed<2>, cubic_run_fixed<3>,
                                             cubic_run_fixed<4>};
  const ChannelKernel simd[] = {HWY_DYNAMIC_DISPATCH(CubicRun1), HWY_DYNAMIC_DISPATCH(CubicRun2),
                                HWY_DYNAMIC_DISPATCH(CubicRun3), HWY_DYNAMIC_DISPATCH(CubicRun4)};
  run_for_channels(frame_offsets_fit(g) ? simd : kTwins, channels, g, w, first, last, row);
}

void cubic_along_x_simd(int channels, const RowGeometry& g, const FixedWalk& w, int first, int last,
                        std::uint8_t* row) {
  const ChannelKernel simd[] = {HWY_DYNAMIC_DISPATCH(CubicAlongX1), HWY_DYNAMIC_DISPATCH(CubicAlongX2),
                                HWY_DYNAMIC_DISPATCH(CubicAlongX3), HWY_DYNAMIC_DISPATCH(CubicAlongX4)};
  run_for_channels(simd, channels, g, w, first, last, row);
}

}  // namespace stfx::kernels
#endif
