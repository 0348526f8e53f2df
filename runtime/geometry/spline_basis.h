// B-spline basis functions (The NURBS Book, algorithms A2.1 and A2.2): the
// span of the knot vector that holds a parameter, and the degree + 1 basis
// functions that are non-zero there. Used by surface.cpp (one point) and
// surface_grid.cpp (rows and columns of a grid).
#pragma once

#include <vector>

namespace stfx::spline {

// The largest span index s in [degree, count - 1] with knots[s] <= x (x = 1,
// the last knot, belongs to the last span).
int find_span(const std::vector<double>& knots, int count, int degree, double x);

// N[span - degree + k](x) for k = 0 .. degree into out[0 .. degree]; they sum
// to 1. `out` holds at least degree + 1 values.
void basis(const std::vector<double>& knots, int span, int degree, double x, double* out);

// The most degree the readers accept (the basis works on the stack).
inline constexpr int kMaxDegree = 15;

}  // namespace stfx::spline
