// Sampling planes in voxel index space (x, y, t): voxel (x, y, t) has its centre
// at integer coordinates and the volume spans [-0.5, dim-0.5] on each axis.
//
// The contract (docs/formats.md): output pixel (i, j) samples the volume at
//   origin + (i + 0.5) * u + (j + 0.5) * v
// so u ("point1" in plane files) and v ("point2") are the per-pixel steps of
// the output's x and y axes. The normal is where the plane goes next in the
// parallel mode; sampling itself does not use it.
#pragma once

#include <string>

#include <glm/vec3.hpp>

namespace stfx {

struct Plane {
  glm::dvec3 normal{0, 0, 1};
  glm::dvec3 origin{0, 0, 0};
  glm::dvec3 u{1, 0, 0};  // point1
  glm::dvec3 v{0, 1, 0};  // point2

  bool operator==(const Plane&) const = default;
};

// A plane from origin and axes, its normal the unit u x v (t forward for the
// identity axes).
Plane plane_from_axes(const glm::dvec3& origin, const glm::dvec3& u, const glm::dvec3& v);

// Where output pixel (i, j) samples the volume.
inline glm::dvec3 sample_point(const Plane& plane, double i, double j) {
  return plane.origin + (i + 0.5) * plane.u + (j + 0.5) * plane.v;
}

// The same plane seen in the coordinates of a component subsampled by
// (sx, sy) in x and y (2, 2 for 4:2:0 chroma; chroma sited between luma
// pixels), for an output whose pixels are `out_scale` times larger than the
// luma output's (1: chroma sampled at every luma output pixel; 2: a chroma
// output of half size).
Plane subsampled_plane(const Plane& luma, int sx, int sy, int out_scale);

// One line in words: "origin (x, y, t), x step (..), y step (..), normal (..)"
// plus what it means (which frame it reproduces, tilt against t).
std::string describe(const Plane& plane);

}  // namespace stfx
