#include "geometry/plane.h"

#include <cmath>
#include <cstdio>

#include <glm/geometric.hpp>

namespace stfx {

Plane plane_from_axes(const glm::dvec3& origin, const glm::dvec3& u, const glm::dvec3& v) {
  Plane plane;
  plane.origin = origin;
  plane.u = u;
  plane.v = v;
  const glm::dvec3 n = glm::cross(u, v);
  const double length = glm::length(n);
  plane.normal = length > 0 ? n / length : glm::dvec3(0, 0, 1);
  return plane;
}

Plane subsampled_plane(const Plane& luma, int sx, int sy, int out_scale) {
  // Luma position p maps to component position ((p.x - c_x) / sx, (p.y - c_y) / sy, p.t)
  // with c = (s - 1) / 2: the component's voxel k covers luma voxels s*k .. s*k+s-1.
  // A component output pixel (i, j) covers out_scale x out_scale luma output
  // pixels, so it samples at luma output coordinates out_scale * (i + 0.5).
  const glm::dvec3 scale(1.0 / sx, 1.0 / sy, 1.0);
  const glm::dvec3 shift((sx - 1) / 2.0 / sx, (sy - 1) / 2.0 / sy, 0.0);
  Plane out;
  out.u = luma.u * scale * static_cast<double>(out_scale);
  out.v = luma.v * scale * static_cast<double>(out_scale);
  out.origin = luma.origin * scale - shift;
  out.normal = luma.normal;
  return out;
}

std::string describe(const Plane& plane) {
  char buf[512];
  const double tilt_u = std::atan2(plane.u.z, std::hypot(plane.u.x, plane.u.y)) * 180.0 / M_PI;
  const double tilt_v = std::atan2(plane.v.z, std::hypot(plane.v.x, plane.v.y)) * 180.0 / M_PI;
  std::snprintf(buf, sizeof buf,
                "origin (%g, %g, %g), x step (%g, %g, %g), y step (%g, %g, %g), normal (%g, %g, %g); "
                "x axis leans %.1f deg into time, y axis %.1f deg",
                plane.origin.x, plane.origin.y, plane.origin.z, plane.u.x, plane.u.y, plane.u.z, plane.v.x, plane.v.y,
                plane.v.z, plane.normal.x, plane.normal.y, plane.normal.z, tilt_u, tilt_v);
  std::string text = buf;
  if (plane.u.z == 0 && plane.v.z == 0) {
    const glm::dvec3 first = sample_point(plane, 0, 0);
    std::snprintf(buf, sizeof buf, " (a frame-parallel plane at t = %g)", first.z);
    text += buf;
  } else if (plane.u.x == 0 && plane.u.y == 0) {
    text += " (x-t cross-section: the output's x axis runs through time)";
  } else if (plane.v.x == 0 && plane.v.y == 0) {
    text += " (y-t cross-section: the output's y axis runs through time)";
  }
  return text;
}

}  // namespace stfx
