#include "gles/row_plan.h"

#include <algorithm>
#include <cmath>

namespace stfx::gles {
namespace {

// Unsigned arithmetic: two's-complement wrap, as the shader's 64-bit sums.
void put_base(const glm::dvec3& start, const glm::dvec3& u, int anchor, std::uint32_t* w) {
  for (int k = 0; k < 3; ++k) {
    const auto at = static_cast<std::uint64_t>(to_fixed(start[k] + anchor * u[k]));
    const auto step = static_cast<std::uint64_t>(to_fixed(u[k]));
    const std::uint64_t base = at - static_cast<std::uint64_t>(static_cast<std::int64_t>(anchor)) * step;
    w[std::size_t{2} * k] = static_cast<std::uint32_t>(base);
    w[std::size_t{2} * k + 1] = static_cast<std::uint32_t>(base >> 32);
  }
  w[6] = 0;
  w[7] = 0;
}

}  // namespace

std::int64_t to_fixed(double value) {
  return std::llround(value * 4294967296.0);
}

void plan_rows(const Plane& plane, Interpolation interpolation, int channels, int width, int height, int w, int h,
               int d, std::vector<std::uint32_t>& words) {
  words.resize(static_cast<std::size_t>(height) * kRowTexels * 4);
  for (int j = 0; j < height; ++j) {
    // The very expression resampler_rows() starts each row from.
    const glm::dvec3 start = plane.origin + 0.5 * plane.u + (j + 0.5) * plane.v;
    // The CPU's own split of the row (and so the CPU's feature checks).
    const RowSpan span = row_span(w, h, d, channels, interpolation, start, plane.u, width);
    const int first = span.first;
    const int last = span.last;
    const int a = span.a;
    const int b = span.b;
    std::uint32_t* row = &words[static_cast<std::size_t>(j) * kRowTexels * 4];
    row[0] = static_cast<std::uint32_t>(first);
    row[1] = static_cast<std::uint32_t>(last);
    row[2] = static_cast<std::uint32_t>(a);
    row[3] = static_cast<std::uint32_t>(b);
    put_base(start, plane.u, first, row + 4);
    put_base(start, plane.u, a, row + 12);
    put_base(start, plane.u, last, row + 20);
  }
}

}  // namespace stfx::gles
