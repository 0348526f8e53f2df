#include "geometry/spline_basis.h"

namespace stfx::spline {

int find_span(const std::vector<double>& knots, int count, int degree, double x) {
  if (x >= knots[static_cast<std::size_t>(count)]) return count - 1;
  if (x <= knots[static_cast<std::size_t>(degree)]) {
    // The first span that is not empty.
    int span = degree;
    while (span < count - 1 && knots[static_cast<std::size_t>(span) + 1] <= x) ++span;
    return span;
  }
  int lo = degree;
  int hi = count;
  while (hi - lo > 1) {  // knots[lo] <= x < knots[hi]
    const int mid = (lo + hi) / 2;
    if (x < knots[static_cast<std::size_t>(mid)]) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  return lo;
}

void basis(const std::vector<double>& knots, int span, int degree, double x, double* out) {
  double left[kMaxDegree + 1];
  double right[kMaxDegree + 1];
  out[0] = 1.0;
  for (int j = 1; j <= degree; ++j) {
    left[j] = x - knots[static_cast<std::size_t>(span + 1 - j)];
    right[j] = knots[static_cast<std::size_t>(span) + static_cast<std::size_t>(j)] - x;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      const double denominator = right[r + 1] + left[j - r];
      const double term = denominator != 0.0 ? out[r] / denominator : 0.0;
      out[r] = saved + right[r + 1] * term;
      saved = left[j - r] * term;
    }
    out[j] = saved;
  }
}

}  // namespace stfx::spline
