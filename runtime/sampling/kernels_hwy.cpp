// Portable SIMD kernels (Google Highway): one source compiled for every
// target Highway knows on this architecture (x86: SSE4, AVX2, AVX-512;
// arm: NEON, SVE; else scalar), the best one this CPU runs chosen at run
// time. See kernels_hwy.h for the contract and kernels_hwy-inl.h for the
// walk they share; cubic is in kernels_hwy_cubic.cpp.
//
// The kernels are vectorised across pixels (a vector of lanes is that many
// consecutive output pixels, every channel handled in turn), and the blend
// runs on whole vectors in the scalar twin's order. Linear is integer
// arithmetic, the same on every target by construction; the floats of cubic
// (kernels_hwy_cubic.cpp) are compiled with -ffp-contract=off
// (runtime/CMakeLists.txt): no fused multiply-add may change a rounding, so
// every target gives the twin's bytes.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sampling/kernels_hwy.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
// foreach_target.h re-includes this file once per target, before highway.h.
#include <hwy/highway.h>

#include "sampling/kernels_hwy-inl.h"
#include "sampling/kernels_hwy.h"
#include "sampling/resampler.h"

HWY_BEFORE_NAMESPACE();
namespace stfx::kernels::HWY_NAMESPACE {

#if HWY_TARGET == HWY_SCALAR
// One lane a vector: the scalar twins are the kernels.
template <int C>
void LinearRun(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  linear_run_fixed<C>(g, w, first, last, row);
}
template <int C>
void NearestRun(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  nearest_run_fixed<C>(g, w, first, last, row);
}
template <int C>
void LinearAlongX(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  linear_run_fixed<C>(g, w, first, last, row);
}
#else
// A grey vector's linear taps where every lane lies in row y of frame t (y
// and t the same in every lane) and its columns x .. x + 1 within 16 of the
// leftmost lane's in one strip: then the four tap rows (y, y + 1 in frames t
// and far_t) are consecutive bytes, read as two 16-byte windows each (at the
// leftmost column and the one after), and each lane's left and right taps
// are bytes of them (TableLookupBytesOr0: within each 128-bit block, so the
// windows are repeated into every block). The same bytes as the gathers;
// false where the lanes are not so placed (nothing written).
HWY_INLINE bool grey_windows(const RowGeometry& g, V x, V y, V t, V far_t, V& a0, V& a1, V& b0, V& b1, V& c0, V& c1,
                             V& e0, V& e1) {
  const D d;
  int frame = 0, row = 0, column = 0;
  V from_lowest = hn::Zero(d);
  if (!in_one_row(x, y, t, frame, row, column, from_lowest) || (column & g.mask) > g.mask - 16) return false;
  const hn::Repartition<std::uint8_t, D> d8;
  // Byte 0 of each 32-bit lane from the window, bytes 1..3 zero (index bit 7).
  const auto index = hn::BitCast(d8, hn::Or(from_lowest, hn::Set(d, static_cast<std::int32_t>(0x80808000u))));
  const std::size_t y0 = static_cast<std::size_t>(row) * g.row_bytes + column_offset(g, column, 1);
  const std::size_t y1 = y0 + (row < g.h - 1 ? g.row_bytes : 0);
  const std::uint8_t* near = g.frames[frame];
  const std::uint8_t* far = g.frames[hn::GetLane(far_t)];
  const auto taps = [&](const std::uint8_t* p, V& left, V& right) HWY_ATTR {
    left = hn::BitCast(d, hn::TableLookupBytesOr0(hn::LoadDup128(d8, p), index));
    right = hn::BitCast(d, hn::TableLookupBytesOr0(hn::LoadDup128(d8, p + 1), index));
  };
  taps(near + y0, a0, a1);
  taps(near + y1, b0, b1);
  taps(far + y0, c0, c1);
  taps(far + y1, e0, e1);
  return true;
}

// Linear for C channels, a vector of pixels at a time: every channel of a
// pixel comes from the words at its two x taps (one word holding both where
// 2C <= 4 bytes and no strip boundary lies between them; lanes where one does
// are redone by the scalar twin).
template <int C>
void LinearRun(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  const D d;
  const int n = static_cast<int>(hn::Lanes(d));
  int i = first;
  if (n > kMaxLanes || n < 4) {
    linear_run_fixed<C>(g, w, i, last, row);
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
  constexpr bool kOneWord = 2 * C <= 4;
  TapSource source(g);
  const Lookahead ahead(w, source.gather ? 4 * n : Lookahead::kDistance);
  for (; i + n - 1 <= last; i += n) {
    const FixedWalk at = w;
    prefetch_block<C>(g, ahead, w, n, true);
    const V wx = x_weight(x_fraction);
    V c0 = hn::Zero(d);
    V c1 = c0;
    V a0, a1, b0, b1, c0w, c1w, e0, e1;
    bool windowed = false;
    if constexpr (C == 1) {
      // Grey, every lane in one row of one frame, within 16 columns of the
      // leftmost in one strip (planes nearly perpendicular to t: most
      // vectors): each tap row is one 16-byte window, its bytes spread to
      // the lanes by a byte shuffle instead of a gather.
      const V far_t = hn::Min(hn::Add(t_whole, one), last_frame);
      windowed = grey_windows(g, x_whole, y_whole, t_whole, far_t, a0, a1, b0, b1, c0w, c1w, e0, e1);
    }
    if (!windowed) linear_taps<C>(g, source, x_whole, y_whole, t_whole, c0, c1, a0, a1, b0, b1, c0w, c1w, e0, e1);
    const V wy = weight15(y_fraction);
    const V wt = weight15(t_fraction);
    const V packed = blend_linear<C>(a0, a1, b0, b1, c0w, c1w, e0, e1, wx, wy, wt);
    store_pixels<C>(packed, row + static_cast<std::size_t>(i) * C);
    if constexpr (kOneWord) {
      if (!windowed) redo_lanes(hn::Ne(c1, hn::Add(c0, hn::Set(d, C))), at, i, row, g, linear_run_fixed<C>);
    }
    advance(x_whole, x_fraction, sx_whole, sx_fraction);
    advance(y_whole, y_fraction, sy_whole, sy_fraction);
    advance(t_whole, t_fraction, st_whole, st_fraction);
  }
  linear_run_fixed<C>(g, w, i, last, row);
}

// Nearest for C channels: each pixel's voxel word, clamped like the scalar
// twin (the caller keeps the run where that changes nothing).
template <int C>
void NearestRun(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  const D d;
  const int n = static_cast<int>(hn::Lanes(d));
  int i = first;
  if (n > kMaxLanes || n < 4) {
    nearest_run_fixed<C>(g, w, i, last, row);
    return;
  }
  const std::int64_t half = std::int64_t{1} << 31;
  w.x += half;
  w.y += half;
  w.t += half;
  V x_whole, y_whole, t_whole, sx_whole, sy_whole, st_whole;
  VU x_fraction, y_fraction, t_fraction, sx_fraction, sy_fraction, st_fraction;
  axis_walk(w.x, w.dx, x_whole, x_fraction, sx_whole, sx_fraction);
  axis_walk(w.y, w.dy, y_whole, y_fraction, sy_whole, sy_fraction);
  axis_walk(w.t, w.dt, t_whole, t_fraction, st_whole, st_fraction);
  const V row_bytes = hn::Set(d, static_cast<std::int32_t>(g.row_bytes));
  const V zero = hn::Zero(d);
  const V last_column = hn::Set(d, g.w - 1);
  const V last_row = hn::Set(d, g.h - 1);
  const V last_frame = hn::Set(d, g.d - 1);
  TapSource source(g);
  const Lookahead ahead(w, source.gather ? 4 * n : Lookahead::kDistance);
  for (; i + n - 1 <= last; i += n) {
    prefetch_block<C>(g, ahead, w, n, false);
    const V x = hn::Min(hn::Max(x_whole, zero), last_column);
    const V y = hn::Min(hn::Max(y_whole, zero), last_row);
    const V t = hn::Min(hn::Max(t_whole, zero), last_frame);
    V frame_offset = zero;
    if (source.gather) {
      frame_offset = source.frame_offset(t);
    } else {
      hn::Store(t, d, source.frame[0]);
    }
    const V word = source.word(0, frame_offset, hn::Add(hn::Mul(y, row_bytes), column<C>(x, g)));
    store_pixels<C>(word, row + static_cast<std::size_t>(i) * C);
    advance(x_whole, x_fraction, sx_whole, sx_fraction);
    advance(y_whole, y_fraction, sy_whole, sy_fraction);
    advance(t_whole, t_fraction, st_whole, st_fraction);
  }
  w.x -= half;
  w.y -= half;
  w.t -= half;
  nearest_run_fixed<C>(g, w, i, last, row);
}

// Linear where the walk steps exactly one voxel along x (x-t cross-sections,
// frames): every pixel of the row has the same y, t and weights, so the C
// channels of consecutive pixels are consecutive bytes of four tap rows and
// the blend runs on bytes, a vector at a time, with no gathers; each byte as
// the scalar twin computes its channel. A strip's last column (its x
// neighbour in the next strip) and strips narrower than a vector go through
// the twin. The loads read at most C bytes past a strip's row: inside the
// volume or its tail padding.
template <int C>
void LinearAlongX(const RowGeometry& g, FixedWalk w, int first, int last, std::uint8_t* row) {
  // Integer arithmetic on bytes: 16-bit lanes, twice a float vector's.
  const hn::ScalableTag<std::int16_t> d16;
  const hn::Rebind<std::uint8_t, decltype(d16)> d8;
  const int iy = whole(w.y);
  const int it = whole(w.t);
  const std::size_t y0 = static_cast<std::size_t>(iy) * g.row_bytes;
  const std::size_t y1 = y0 + (iy < g.h - 1 ? g.row_bytes : 0);
  const std::uint8_t* f0 = g.frames[it];
  const std::uint8_t* f1 = g.frames[it < g.d - 1 ? it + 1 : it];
  const auto wx = hn::Set(d16, static_cast<std::int16_t>(2 * fraction_weight(w.x)));
  const auto wy = hn::Set(d16, static_cast<std::int16_t>(fraction_weight15(w.y)));
  const auto wt = hn::Set(d16, static_cast<std::int16_t>(fraction_weight15(w.t)));
  // A tap of weight 0 changes nothing (lerp15(p, q, 0) is p) and is not
  // read: x on a voxel centre, y on a row, t on a frame. The walk is the same
  // for the whole row, so the branches are.
  const bool x_centred = fraction_weight(w.x) == 0;
  const bool y_on_row = fraction_weight15(w.y) == 0;
  const bool t_on_frame = fraction_weight15(w.t) == 0;
  const auto tap = [&](const std::uint8_t* p) __attribute__((always_inline)) {
    return hn::ShiftLeft<7>(hn::PromoteTo(d16, hn::LoadU(d8, p)));
  };
  const auto twin = [&](int from, int to) { twin_pixels(linear_run_fixed<C>, g, w, first, from, to, row); };
  const auto block = [&](std::size_t at, std::uint8_t * out) __attribute__((always_inline)) {
    const auto pair = [&](const std::uint8_t* p) __attribute__((always_inline)) {
      const auto left = tap(p + at);
      return x_centred ? left : lerp15_lanes(left, tap(p + at + C), wx);
    };
    const auto frame = [&](const std::uint8_t* f) __attribute__((always_inline)) {
      const auto a = pair(f + y0);
      return y_on_row ? a : lerp15_lanes(a, pair(f + y1), wy);
    };
    const auto near = frame(f0);
    const auto mixed = t_on_frame ? near : lerp15_lanes(near, frame(f1), wt);
    hn::StoreU(hn::DemoteTo(d8, rounded_byte(mixed)), d8, out);
  };
  // A strip's last column has its x neighbour in the next strip.
  const auto edges = [&](int i, int end, int x) {
    if (((x + (end - i)) & g.mask) == g.mask) twin(end, end);
  };
  along_x_strips<C>(g, w, first, last, row, static_cast<int>(hn::Lanes(d16)), twin, block, edges);
}

#endif  // HWY_TARGET == HWY_SCALAR

// Y, U, V bytes of n pixels of C interleaved channels (grey and grey +
// alpha: R = G = B; RGBA: the alpha ignored) with 16-bit fixed-point
// coefficients (colour.cpp's rgb_to_yuv): bias + cr*r + cg*g + cb*b, shifted
// right 16. The results lie in 16..240, so the demotion never saturates.
template <int C>
void YuvOfPixels(const std::uint8_t* src, int n, const std::int32_t* coefficients, std::uint8_t* y, std::uint8_t* u,
                 std::uint8_t* v) {
  const D d;
  const D8 d8;
  const int lanes = static_cast<int>(hn::Lanes(d));
  std::uint8_t* outs[3] = {y, u, v};
  int i = 0;
  for (; i + lanes <= n; i += lanes) {
    const std::uint8_t* p = src + static_cast<std::ptrdiff_t>(i) * C;
    hn::Vec<D8> r8, g8, b8, a8;
    if constexpr (C == 1) {
      r8 = g8 = b8 = hn::LoadU(d8, p);
    } else if constexpr (C == 2) {
      hn::LoadInterleaved2(d8, p, r8, a8);
      g8 = b8 = r8;
    } else if constexpr (C == 3) {
      hn::LoadInterleaved3(d8, p, r8, g8, b8);
    } else {
      hn::LoadInterleaved4(d8, p, r8, g8, b8, a8);
    }
    const V vr = hn::PromoteTo(d, r8);
    const V vg = hn::PromoteTo(d, g8);
    const V vb = hn::PromoteTo(d, b8);
    for (int k = 0; k < 3; ++k) {
      const std::int32_t* c = coefficients + std::ptrdiff_t{4} * k;  // bias, cr, cg, cb
      const V sum = hn::Add(hn::Add(hn::Set(d, c[0]), hn::Mul(hn::Set(d, c[1]), vr)),
                            hn::Add(hn::Mul(hn::Set(d, c[2]), vg), hn::Mul(hn::Set(d, c[3]), vb)));
      hn::StoreU(hn::DemoteTo(d8, hn::ShiftRight<16>(sum)), d8, outs[k] + i);
    }
  }
  for (; i < n; ++i) {
    const std::uint8_t* p = src + static_cast<std::ptrdiff_t>(i) * C;
    const int r = p[0];
    const int g = C >= 3 ? p[1] : p[0];
    const int b = C >= 3 ? p[2] : p[0];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t* c = coefficients + std::ptrdiff_t{4} * k;
      outs[k][i] = static_cast<std::uint8_t>((c[0] + c[1] * r + c[2] * g + c[3] * b) >> 16);
    }
  }
}

#define STFX_YUV_OF_PIXELS(C)                                                                            \
  void YuvOfPixels##C(const std::uint8_t* src, int n, const std::int32_t* coefficients, std::uint8_t* y, \
                      std::uint8_t* u, std::uint8_t* v) {                                                \
    YuvOfPixels<C>(src, n, coefficients, y, u, v);                                                       \
  }
STFX_YUV_OF_PIXELS(1)
STFX_YUV_OF_PIXELS(2)
STFX_YUV_OF_PIXELS(3)
STFX_YUV_OF_PIXELS(4)
#undef STFX_YUV_OF_PIXELS

// out[c] = (a[2c] + a[2c + 1] + b[2c] + b[2c + 1] + 2) >> 2 for c < pairs:
// the mean of each 2x2 block of two rows (4:2:0 chroma), 16-bit lanes each
// holding one pair of bytes.
void MeanOfPairs(const std::uint8_t* a, const std::uint8_t* b, int pairs, std::uint8_t* out) {
  int c = 0;
#if HWY_TARGET != HWY_SCALAR  // (one lane cannot hold a pair of bytes)
  const hn::ScalableTag<std::uint16_t> d16;
  const hn::Repartition<std::uint8_t, decltype(d16)> d8;
  const hn::RebindToSigned<decltype(d16)> di16;  // (Highway demotes signed 16-bit lanes to bytes)
  const hn::Rebind<std::uint8_t, decltype(di16)> half8;
  const int lanes = static_cast<int>(hn::Lanes(d16));
  const auto low = hn::Set(d16, 0xFF);
  const auto two = hn::Set(d16, 2);
  for (; c + lanes <= pairs; c += lanes) {
    const auto pa = hn::BitCast(d16, hn::LoadU(d8, a + std::ptrdiff_t{2} * c));
    const auto pb = hn::BitCast(d16, hn::LoadU(d8, b + std::ptrdiff_t{2} * c));
    const auto sum = hn::Add(hn::Add(hn::And(pa, low), hn::ShiftRight<8>(pa)),
                             hn::Add(hn::Add(hn::And(pb, low), hn::ShiftRight<8>(pb)), two));
    hn::StoreU(hn::DemoteTo(half8, hn::BitCast(di16, hn::ShiftRight<2>(sum))), half8, out + c);
  }
#endif
  for (; c < pairs; ++c) {
    const std::ptrdiff_t at = std::ptrdiff_t{2} * c;
    out[c] = static_cast<std::uint8_t>((a[at] + a[at + 1] + b[at] + b[at + 1] + 2) >> 2);
  }
}

std::int64_t CompiledTarget() {
  return HWY_TARGET;
}

STFX_PER_CHANNELS(LinearRun)
STFX_PER_CHANNELS(NearestRun)
STFX_PER_CHANNELS(LinearAlongX)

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
STFX_EXPORT_CHANNELS(LinearRun);
STFX_EXPORT_CHANNELS(NearestRun);
STFX_EXPORT_CHANNELS(LinearAlongX);
HWY_EXPORT(YuvOfPixels1);
HWY_EXPORT(YuvOfPixels2);
HWY_EXPORT(YuvOfPixels3);
HWY_EXPORT(YuvOfPixels4);
HWY_EXPORT(MeanOfPairs);
HWY_EXPORT(CompiledTarget);

// Frames over 2 GiB (offsets beyond 32 bits) take the scalar twins.
void nearest_run_simd(int channels, const RowGeometry& g, const FixedWalk& w, int first, int last, std::uint8_t* row) {
  static constexpr ChannelKernel kTwins[] = {nearest_run_fixed<1>, nearest_run_fixed<2>, nearest_run_fixed<3>,
                                             nearest_run_fixed<4>};
  const ChannelKernel simd[] = {HWY_DYNAMIC_DISPATCH(NearestRun1), HWY_DYNAMIC_DISPATCH(NearestRun2),
                                HWY_DYNAMIC_DISPATCH(NearestRun3), HWY_DYNAMIC_DISPATCH(NearestRun4)};
  run_for_channels(frame_offsets_fit(g) ? simd : kTwins, channels, g, w, first, last, row);
}

// Frames over 2 GiB (offsets beyond 32 bits) take the scalar twins.
void linear_run_simd(int channels, const RowGeometry& g, const FixedWalk& w, int first, int last, std::uint8_t* row) {
  static constexpr ChannelKernel kTwins[] = {linear_run_fixed<1>, linear_run_fixed<2>, linear_run_fixed<3>,
                                             linear_run_fixed<4>};
  const ChannelKernel simd[] = {HWY_DYNAMIC_DISPATCH(LinearRun1), HWY_DYNAMIC_DISPATCH(LinearRun2),
                                HWY_DYNAMIC_DISPATCH(LinearRun3), HWY_DYNAMIC_DISPATCH(LinearRun4)};
  run_for_channels(frame_offsets_fit(g) ? simd : kTwins, channels, g, w, first, last, row);
}

void linear_along_x_simd(int channels, const RowGeometry& g, const FixedWalk& w, int first, int last,
                         std::uint8_t* row) {
  const ChannelKernel simd[] = {HWY_DYNAMIC_DISPATCH(LinearAlongX1), HWY_DYNAMIC_DISPATCH(LinearAlongX2),
                                HWY_DYNAMIC_DISPATCH(LinearAlongX3), HWY_DYNAMIC_DISPATCH(LinearAlongX4)};
  run_for_channels(simd, channels, g, w, first, last, row);
}

void mean_of_pairs(const std::uint8_t* a, const std::uint8_t* b, int pairs, std::uint8_t* out) {
  HWY_DYNAMIC_DISPATCH(MeanOfPairs)(a, b, pairs, out);
}

void yuv_of_pixels(int channels, const std::uint8_t* src, int n, const std::int32_t* coefficients, std::uint8_t* y,
                   std::uint8_t* u, std::uint8_t* v) {
  switch (channels) {
    case 1:
      return HWY_DYNAMIC_DISPATCH(YuvOfPixels1)(src, n, coefficients, y, u, v);
    case 2:
      return HWY_DYNAMIC_DISPATCH(YuvOfPixels2)(src, n, coefficients, y, u, v);
    case 3:
      return HWY_DYNAMIC_DISPATCH(YuvOfPixels3)(src, n, coefficients, y, u, v);
    default:
      return HWY_DYNAMIC_DISPATCH(YuvOfPixels4)(src, n, coefficients, y, u, v);
  }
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
