#include "geometry/surface.h"

#include <algorithm>
#include <cmath>

#include "geometry/spline_basis.h"

namespace stfx {

Surface surface_of_plane(const Plane& plane) {
  Surface surface;
  surface.kind = SurfaceKind::Plane;
  surface.plane = plane;
  return surface;
}

std::vector<double> clamped_uniform_knots(int count, int degree) {
  std::vector<double> knots;
  knots.reserve(static_cast<std::size_t>(count) + static_cast<std::size_t>(degree) + 1);
  for (int k = 0; k <= degree; ++k) knots.push_back(0.0);
  const int inner = count - degree - 1;
  for (int k = 1; k <= inner; ++k) knots.push_back(static_cast<double>(k) / (inner + 1));
  for (int k = 0; k <= degree; ++k) knots.push_back(1.0);
  return knots;
}

namespace {

// Bilinear at the map's own pixel centres, clamped at its edges.
double map_value(const GreyMap& map, double u, double v) {
  const double x = std::clamp(u * map.width - 0.5, 0.0, map.width - 1.0);
  const double y = std::clamp(v * map.height - 0.5, 0.0, map.height - 1.0);
  const int x0 = std::min(static_cast<int>(x), map.width - 1);
  const int y0 = std::min(static_cast<int>(y), map.height - 1);
  const int x1 = std::min(x0 + 1, map.width - 1);
  const int y1 = std::min(y0 + 1, map.height - 1);
  const double fx = x - x0;
  const double fy = y - y0;
  const auto at = [&](int px, int py) {
    return static_cast<double>(map.values[static_cast<std::size_t>(py) * map.width + px]);
  };
  const double top = at(x0, y0) + (at(x1, y0) - at(x0, y0)) * fx;
  const double bottom = at(x0, y1) + (at(x1, y1) - at(x0, y1)) * fx;
  return top + (bottom - top) * fy;
}

glm::dvec3 spline_point(const SplineSurface& s, double u, double v) {
  double nu[spline::kMaxDegree + 1];
  double nv[spline::kMaxDegree + 1];
  const int su = spline::find_span(s.knots_u, s.columns, s.degree_u, u);
  const int sv = spline::find_span(s.knots_v, s.rows, s.degree_v, v);
  spline::basis(s.knots_u, su, s.degree_u, u, nu);
  spline::basis(s.knots_v, sv, s.degree_v, v, nv);
  glm::dvec3 sum(0.0);
  double weight = 0.0;
  for (int b = 0; b <= s.degree_v; ++b) {
    for (int a = 0; a <= s.degree_u; ++a) {
      const std::size_t k = static_cast<std::size_t>(sv - s.degree_v + b) * s.columns + (su - s.degree_u + a);
      const double w = nu[a] * nv[b] * (s.weights.empty() ? 1.0 : s.weights[k]);
      sum += w * s.points[k];
      weight += w;
    }
  }
  return s.weights.empty() ? sum : sum / weight;  // a non-rational basis sums to 1 (as the grid rows)
}

std::optional<glm::dvec3> mesh_point(const MeshSurface& mesh, double u, double v) {
  for (const auto& tri : mesh.triangles) {
    const glm::dvec2 a = mesh.uvs[static_cast<std::size_t>(tri[0])];
    const glm::dvec2 b = mesh.uvs[static_cast<std::size_t>(tri[1])];
    const glm::dvec2 c = mesh.uvs[static_cast<std::size_t>(tri[2])];
    const double area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    if (area == 0.0) continue;
    const double wb = ((u - a.x) * (c.y - a.y) - (c.x - a.x) * (v - a.y)) / area;
    const double wc = ((b.x - a.x) * (v - a.y) - (u - a.x) * (b.y - a.y)) / area;
    const double wa = 1.0 - wb - wc;
    constexpr double kEdge = -1e-12;  // points on a shared edge belong to a triangle
    if (wa < kEdge || wb < kEdge || wc < kEdge) continue;
    return wa * mesh.positions[static_cast<std::size_t>(tri[0])] +
           wb * mesh.positions[static_cast<std::size_t>(tri[1])] +
           wc * mesh.positions[static_cast<std::size_t>(tri[2])];
  }
  return std::nullopt;
}

}  // namespace

std::optional<double> quadric_t(const QuadricSurface& q, const VolumeExtent& extent, double x, double y) {
  const auto& a = q.coefficients;
  const bool unit = q.space == QuadricSpace::Unit;
  // Unit space: voxel centre 0 .. size - 1 maps to -1 .. 1.
  const auto to_unit = [](double p, int size) { return size > 1 ? -1.0 + 2.0 * p / (size - 1) : 0.0; };
  const double px = unit ? to_unit(x, extent.width) : x;
  const double py = unit ? to_unit(y, extent.height) : y;
  // F = A t^2 + B t + C - value.
  const double qa = a[2];
  const double qb = a[4] * py + a[5] * px + a[8];
  const double qc = a[0] * px * px + a[1] * py * py + a[3] * px * py + a[6] * px + a[7] * py + a[9] - q.value;
  double root = 0.0;
  if (qa == 0.0) {
    if (qb == 0.0) return std::nullopt;
    root = -qc / qb;
  } else {
    const double discriminant = qb * qb - 4.0 * qa * qc;
    if (discriminant < 0.0) return std::nullopt;
    // The stable pair: no cancellation between -B and the square root.
    const double half = -0.5 * (qb + std::copysign(std::sqrt(discriminant), qb));
    const double r1 = half / qa;
    const double r2 = half != 0.0 ? qc / half : r1;
    root = q.root == QuadricRoot::Low ? std::min(r1, r2) : std::max(r1, r2);
  }
  if (!std::isfinite(root)) return std::nullopt;
  if (!unit) return root;
  return extent.depth > 1 ? (root + 1.0) * (extent.depth - 1) / 2.0 : 0.0;
}

std::optional<glm::dvec3> evaluate(const Surface& surface, const VolumeExtent& extent, double u, double v) {
  const double x = u * extent.width - 0.5;
  const double y = v * extent.height - 0.5;
  switch (surface.kind) {
    case SurfaceKind::Plane:
      return surface.plane.origin + (u * extent.width) * surface.plane.u + (v * extent.height) * surface.plane.v;
    case SurfaceKind::Heightfield: {
      const HeightfieldSurface& h = surface.heightfield;
      const double m = h.map ? map_value(*h.map, u, v) : (h.function ? h.function->at(u, v) : 0.0);
      const double t = h.t_black + (h.t_white - h.t_black) * m;
      if (!std::isfinite(t)) return std::nullopt;
      return glm::dvec3(x, y, t);
    }
    case SurfaceKind::Quadric: {
      const auto t = quadric_t(surface.quadric, extent, x, y);
      if (!t) return std::nullopt;
      return glm::dvec3(x, y, *t);
    }
    case SurfaceKind::Bezier:
    case SurfaceKind::Nurbs:
      return spline_point(surface.spline, u, v);
    case SurfaceKind::Mesh:
      return mesh_point(surface.mesh, u, v);
  }
  return std::nullopt;
}

}  // namespace stfx
