#include "live/effect.h"

#include <algorithm>
#include <cmath>

namespace stfx {

Result<void> PassthroughEffect::render(const RenderContext& ctx, Frame& out) {
  return ctx.renderer.copy_newest(out.planes[0]);
}

void crossfade(const Frame& a, const Frame& b, double weight, Frame& out, int threads) {
  const auto w = static_cast<std::uint32_t>(std::clamp(std::lround(weight * 256.0), 0L, 256L));
  const std::uint8_t* pa = a.planes[0].pixels.data();
  const std::uint8_t* pb = b.planes[0].pixels.data();
  std::uint8_t* po = out.planes[0].pixels.data();
  const auto n = static_cast<std::ptrdiff_t>(out.planes[0].pixels.size());
  const std::uint32_t iw = 256 - w;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    po[i] = static_cast<std::uint8_t>((pa[i] * iw + pb[i] * w + 128) >> 8);
  }
}

void fill(Frame& out, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  std::uint8_t* p = out.planes[0].pixels.data();
  const std::size_t n = out.planes[0].pixels.size() / 3;
  for (std::size_t i = 0; i < n; ++i, p += 3) {
    p[0] = r;
    p[1] = g;
    p[2] = b;
  }
}

}  // namespace stfx
