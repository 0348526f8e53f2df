#include "view/surface_handles.h"

#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace stfx {
namespace {

// The corners of a plane surface in handle order, and the plane through
// three of them.
std::array<glm::dvec3, 4> plane_corners(const Plane& plane, const VolumeExtent& extent) {
  const glm::dvec3 across = plane.u * static_cast<double>(extent.width);
  const glm::dvec3 down = plane.v * static_cast<double>(extent.height);
  return {plane.origin, plane.origin + across, plane.origin + down, plane.origin + across + down};
}

// World units per pixel of the view at `point` (perspective: its depth).
double pixel_size_at(const ViewGeometry& geometry, const glm::dvec3& point) {
  if (!geometry.perspective) return geometry.spacing;
  const double depth = glm::dot(point - geometry.eye, geometry.forward);
  const double centre_depth = glm::length(geometry.centre - geometry.eye);
  if (depth <= 1e-9 || centre_depth <= 0) return geometry.spacing;
  return geometry.spacing * depth / centre_depth;
}

}  // namespace

std::vector<glm::dvec3> surface_handles(const Surface& surface, const VolumeExtent& extent) {
  switch (surface.kind) {
    case SurfaceKind::Plane: {
      const auto corners = plane_corners(surface.plane, extent);
      return {corners.begin(), corners.end()};
    }
    case SurfaceKind::Bezier:
    case SurfaceKind::Nurbs:
      return surface.spline.points;
    case SurfaceKind::Heightfield:
    case SurfaceKind::Quadric:
    case SurfaceKind::Mesh:
      break;
  }
  return {};
}

void move_handle(Surface& surface, const VolumeExtent& extent, int handle, const glm::dvec3& position) {
  if (surface.kind == SurfaceKind::Bezier || surface.kind == SurfaceKind::Nurbs) {
    auto& points = surface.spline.points;
    if (handle >= 0 && static_cast<std::size_t>(handle) < points.size()) points[handle] = position;
    return;
  }
  if (surface.kind != SurfaceKind::Plane || handle < 0 || handle > 3 || extent.width < 1 || extent.height < 1) return;
  auto corners = plane_corners(surface.plane, extent);
  // Corners 0 and 3 are opposite, and 1 and 2: the opposite corner of k is 3 - k.
  const glm::dvec3 delta = position - corners[handle];
  for (int k = 0; k < 4; ++k) {
    if (k == handle) {
      corners[k] = position;
    } else if (k != 3 - handle) {
      corners[k] += 0.5 * delta;
    }
  }
  surface.plane.origin = corners[0];
  surface.plane.u = (corners[1] - corners[0]) / static_cast<double>(extent.width);
  surface.plane.v = (corners[2] - corners[0]) / static_cast<double>(extent.height);
}

void move_along_t(Surface& surface, const VolumeExtent& extent, double dt) {
  switch (surface.kind) {
    case SurfaceKind::Plane:
      surface.plane.origin.z += dt;
      return;
    case SurfaceKind::Bezier:
    case SurfaceKind::Nurbs:
      for (auto& point : surface.spline.points) point.z += dt;
      return;
    case SurfaceKind::Heightfield:
      surface.heightfield.t_black += dt;
      surface.heightfield.t_white += dt;
      return;
    case SurfaceKind::Mesh:
      for (auto& position : surface.mesh.positions) position.z += dt;
      return;
    case SurfaceKind::Quadric:
      break;
  }
  QuadricSurface& q = surface.quadric;
  double d = dt;
  if (q.space == QuadricSpace::Unit) {
    if (extent.depth <= 1) return;
    d = 2.0 * dt / (extent.depth - 1);  // unit t spans the depth's voxel centres as [-1, 1]
  }
  // F(x, y, t - d), expanded: the terms in t give x, y, t and constant terms.
  auto& a = q.coefficients;
  const double a8 = a[8];
  a[6] -= a[5] * d;
  a[7] -= a[4] * d;
  a[8] -= 2.0 * a[2] * d;
  a[9] += a[2] * d * d - a8 * d;
}

int pick_handle(const ViewGeometry& geometry, const std::vector<glm::dvec3>& handles, double px, double py,
                double radius) {
  int best = -1;
  double best_distance = radius * radius;
  double best_depth = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < handles.size(); ++k) {
    double hx = 0;
    double hy = 0;
    if (!geometry.project(handles[k], hx, hy)) continue;
    const double distance = (hx - px) * (hx - px) + (hy - py) * (hy - py);
    const double depth = glm::dot(handles[k], geometry.forward);
    if (distance > best_distance || (distance == best_distance && depth >= best_depth && best >= 0)) continue;
    best = static_cast<int>(k);
    best_distance = distance;
    best_depth = depth;
  }
  return best;
}

glm::dvec3 drag_position(const ViewGeometry& geometry, const glm::dvec3& start, double dx, double dy, DragAxis axis) {
  const double size = pixel_size_at(geometry, start);
  if (axis == DragAxis::Time) return start + glm::dvec3(0, 0, -dy * size);
  return start + (dx * size) * geometry.right + (dy * size) * geometry.down;
}

}  // namespace stfx
