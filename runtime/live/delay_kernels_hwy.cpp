// The delay sampler's blend (delay_sampler.cpp), vectorised with Google
// Highway for every SIMD target of the architecture (x86: SSE4, AVX2,
// AVX-512; arm: NEON, SVE), the best one this CPU runs chosen at run time. A
// vector's lanes are that many consecutive pixels: each lane's two frames
// come from the slot offset table, its two RGB words from one gather each
// (every frame an offset from one base), and every channel is blended with
// the scalar path's integer formula, so every target gives its bytes.
#include <cstddef>
#include <cstdint>
#include <cstring>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "live/delay_kernels_hwy.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
// foreach_target.h re-includes this file once per target, before highway.h.
#include <hwy/highway.h>

#include "live/delay_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace stfx::delay::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Pixels [0, result) of the chunk, blended; the caller does the rest (fewer
// than a vector, or every pixel where the target has one lane).
int BlendPixels(const DelayFrames& frames, const std::int32_t* q, int n, std::size_t offset, std::uint8_t* out) {
#if HWY_TARGET == HWY_SCALAR
  (void)frames, (void)q, (void)n, (void)offset, (void)out;
  return 0;
#else
  using D = hn::ScalableTag<std::int32_t>;
  const D d;
  const hn::Rebind<std::uint8_t, D> d8;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto* base = reinterpret_cast<const std::int32_t*>(frames.base);
  const auto byte = hn::Set(d, 0xFF);
  const auto last_age = hn::Set(d, frames.max_age);
  const auto round = hn::Set(d, 128);
  const auto full = hn::Set(d, 256);
  // Lane k's byte offset in a frame: offset + 3 (i + k).
  const auto step = hn::Mul(hn::Iota(d, 0), hn::Set(d, 3));
  int i = 0;
  for (; i + lanes <= n; i += lanes) {
    for (int k = 0; k < lanes; k += kPrefetchEvery) {
      if (i + k + kAhead >= n) break;
      const int g = q[i + k + kAhead] >> 8;
      const std::size_t ahead = offset + std::size_t{3} * static_cast<std::size_t>(i + k + kAhead);
      __builtin_prefetch(frames.base + frames.slots[g] + ahead);
      __builtin_prefetch(frames.base + frames.slots[g < frames.max_age ? g + 1 : g] + ahead);
    }
    const auto fixed = hn::LoadU(d, q + i);
    const std::int32_t first = hn::GetLane(fixed);
    const std::size_t at = offset + std::size_t{3} * static_cast<std::size_t>(i);
    if ((first & 255) == 0 && hn::AllTrue(d, hn::Eq(fixed, hn::Set(d, first)))) {
      // One whole frame for the whole vector (Liquid Time's settled field,
      // a constant delay): the blend is that frame's bytes.
      std::memcpy(out + std::ptrdiff_t{3} * i, frames.base + frames.slots[first >> 8] + at,
                  std::size_t{3} * static_cast<std::size_t>(lanes));
      continue;
    }
    const auto age = hn::ShiftRight<8>(fixed);
    const auto w = hn::And(fixed, byte);
    const auto iw = hn::Sub(full, w);
    const auto pixel = hn::Add(hn::Set(d, static_cast<std::int32_t>(at)), step);
    const auto near = hn::GatherIndex(d, frames.slots, age);
    const auto far = hn::GatherIndex(d, frames.slots, hn::Min(hn::Add(age, hn::Set(d, 1)), last_age));
    const auto a = hn::GatherOffset(d, base, hn::Add(near, pixel));
    const auto b = hn::GatherOffset(d, base, hn::Add(far, pixel));
    const auto channel = [&](int c) {
      const auto ac = hn::And(hn::ShiftRightSame(a, 8 * c), byte);
      const auto bc = hn::And(hn::ShiftRightSame(b, 8 * c), byte);
      return hn::DemoteTo(d8, hn::ShiftRight<8>(hn::Add(hn::Add(hn::Mul(ac, iw), hn::Mul(bc, w)), round)));
    };
    hn::StoreInterleaved3(channel(0), channel(1), channel(2), d8, out + std::ptrdiff_t{3} * i);
  }
  return i;
#endif
}

}  // namespace stfx::delay::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace stfx::delay {

HWY_EXPORT(BlendPixels);

int blend_pixels(const DelayFrames& frames, const std::int32_t* q, int n, std::size_t offset, std::uint8_t* out) {
  return HWY_DYNAMIC_DISPATCH(BlendPixels)(frames, q, n, offset, out);
}

}  // namespace stfx::delay
#endif
