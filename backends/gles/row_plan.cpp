#include "gles/row_plan.h"

#include <algorithm>
#include <cmath>

namespace stfx::gles {
namespace {

constexpr double kTolerance = 7.62939453125e-06;  // 2^-17: resampler.cpp's (VTK's) border tolerance
// kernels::kFixedMargin in runtime/sampling/kernels_x86.h: the interior the
// CPU kernels keep to on each axis.
constexpr double kFixedMargin = 1e-5;

// resampler.cpp's inside_range(): the pixels whose double sample point is
// inside on every axis, found analytically and settled with the exact test.
void inside_range(const glm::dvec3& dims, const glm::dvec3& start, const glm::dvec3& step, int width, int& first,
                  int& last) {
  const auto in = [&](int i) {
    const glm::dvec3 p = start + static_cast<double>(i) * step;
    for (int a = 0; a < 3; ++a) {
      if (!(p[a] >= -0.5 - kTolerance && p[a] <= dims[a] - 0.5 + kTolerance)) return false;
    }
    return true;
  };
  double lo = 0.0;
  double hi = width - 1.0;
  for (int a = 0; a < 3; ++a) {
    const double lower = -0.5 - kTolerance;
    const double upper = dims[a] - 0.5 + kTolerance;
    if (step[a] == 0.0) {
      if (start[a] < lower || start[a] > upper) {
        first = 1;
        last = 0;
        return;
      }
      continue;
    }
    double i0 = (lower - start[a]) / step[a];
    double i1 = (upper - start[a]) / step[a];
    if (i0 > i1) std::swap(i0, i1);
    lo = std::max(lo, i0);
    hi = std::min(hi, i1);
  }
  if (lo > hi) {
    first = 1;
    last = 0;
    return;
  }
  first = static_cast<int>(std::ceil(lo));
  last = static_cast<int>(std::floor(hi));
  while (first > 0 && in(first - 1)) --first;
  while (first <= last && !in(first)) ++first;
  while (last < width - 1 && in(last + 1)) ++last;
  while (last >= first && !in(last)) --last;
}

// resampler.cpp's clip_axis(): narrows [first, last] to sx + i * ux in [lo, hi].
void clip_axis(double sx, double ux, double lo, double hi, int& first, int& last) {
  const auto ok = [&](int i) {
    const double x = sx + i * ux;
    return x >= lo && x <= hi;
  };
  if (first > last) return;
  if (ux == 0.0) {
    if (!ok(first)) last = first - 1;
    return;
  }
  double i0 = (lo - sx) / ux;
  double i1 = (hi - sx) / ux;
  if (i0 > i1) std::swap(i0, i1);
  const double a = std::max(static_cast<double>(first), std::ceil(i0));
  const double b = std::min(static_cast<double>(last), std::floor(i1));
  if (a > b) {
    last = first - 1;
    return;
  }
  int new_first = static_cast<int>(a);
  int new_last = static_cast<int>(b);
  while (new_first > first && ok(new_first - 1)) --new_first;
  while (new_first <= new_last && !ok(new_first)) ++new_first;
  while (new_last < last && ok(new_last + 1)) ++new_last;
  while (new_last >= new_first && !ok(new_last)) --new_last;
  first = new_first;
  last = new_last;
}

// resampler.cpp's plan_row(): the part [a, b] its fixed-point kernels take.
void kernel_range(const glm::dvec3& dims, const glm::dvec3& start, const glm::dvec3& u, Interpolation interpolation,
                  int channels, int& a, int& b) {
#if defined(__x86_64__)  // STFX_HAVE_X86_KERNELS
  const double m = kFixedMargin;
  if (interpolation == Interpolation::Nearest) {
    for (int k = 0; k < 3; ++k) clip_axis(start[k], u[k], -0.5 + m, dims[k] - 0.5 - m, a, b);
    return;
  }
  if (interpolation == Interpolation::Linear && channels >= 3 && __builtin_cpu_supports("sse4.1") != 0) {
    for (int k = 0; k < 3; ++k) clip_axis(start[k], u[k], m, dims[k] - 1 - m, a, b);
    return;
  }
#else
  (void)dims, (void)start, (void)u, (void)interpolation, (void)channels;
#endif
  b = a - 1;  // no kernel: every pixel in double
}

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
  const glm::dvec3 dims(w, h, d);
  for (int j = 0; j < height; ++j) {
    // The very expression resampler_rows() starts each row from.
    const glm::dvec3 start = plane.origin + 0.5 * plane.u + (j + 0.5) * plane.v;
    int first = 0;
    int last = -1;
    inside_range(dims, start, plane.u, width, first, last);
    int a = first;
    int b = last;
    if (first <= last) kernel_range(dims, start, plane.u, interpolation, channels, a, b);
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
