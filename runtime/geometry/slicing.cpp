#include "geometry/slicing.h"

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

namespace stfx {

namespace {

glm::dvec3 normalized_or(const glm::dvec3& v, const glm::dvec3& fallback) {
  const double length = glm::length(v);
  return length > 1e-12 ? v / length : fallback;
}

// An orthonormal frame (e1 along u, e2 in the u-v plane) and the coefficients
// u = a e1, v = b e1 + c e2; the normal is kept as coordinates in that frame.
struct RigidFrame {
  glm::dmat3 rotation;
  double a = 0, b = 0, c = 0;
  glm::dvec3 normal_local;
  bool valid = false;
};

RigidFrame decompose(const Plane& p) {
  RigidFrame f;
  const double a = glm::length(p.u);
  if (a < 1e-12) return f;
  const glm::dvec3 e1 = p.u / a;
  const double b = glm::dot(p.v, e1);
  const glm::dvec3 w = p.v - b * e1;
  const double c = glm::length(w);
  if (c < 1e-12) return f;
  const glm::dvec3 e2 = w / c;
  const glm::dvec3 e3 = glm::cross(e1, e2);
  f.rotation = glm::dmat3(e1, e2, e3);
  f.a = a;
  f.b = b;
  f.c = c;
  f.normal_local = glm::transpose(f.rotation) * p.normal;
  f.valid = true;
  return f;
}

}  // namespace

Plane lerp_plane(const Plane& a, const Plane& b, double s) {
  Plane p;
  p.origin = a.origin + s * (b.origin - a.origin);
  p.u = a.u + s * (b.u - a.u);
  p.v = a.v + s * (b.v - a.v);
  const glm::dvec3 uv = glm::cross(p.u, p.v);
  p.normal = normalized_or(a.normal + s * (b.normal - a.normal), normalized_or(uv, a.normal));
  return p;
}

Plane slerp_plane(const Plane& a, const Plane& b, double s) {
  const RigidFrame fa = decompose(a);
  const RigidFrame fb = decompose(b);
  if (!fa.valid || !fb.valid) return lerp_plane(a, b, s);
  const glm::dquat qa = glm::quat_cast(fa.rotation);
  const glm::dquat qb = glm::quat_cast(fb.rotation);
  const glm::dmat3 r = glm::mat3_cast(glm::slerp(qa, qb, s));  // glm::slerp takes the short way
  const double ca = fa.a + s * (fb.a - fa.a);
  const double cb = fa.b + s * (fb.b - fa.b);
  const double cc = fa.c + s * (fb.c - fa.c);
  Plane p;
  p.origin = a.origin + s * (b.origin - a.origin);
  p.u = ca * r[0];
  p.v = cb * r[0] + cc * r[1];
  p.normal = normalized_or(r * (fa.normal_local + s * (fb.normal_local - fa.normal_local)), r[2]);
  return p;
}

Plane slice_plane(const std::vector<Plane>& keys, const SliceOptions& options, int slices, int k) {
  const Plane& front = keys.front();
  if (keys.size() == 1) {  // parallel, one plane: a step of one voxel along the normal (or t)
    const glm::dvec3 step = options.constrain_t ? glm::dvec3(0, 0, 1) : normalized_or(front.normal, {0, 0, 1});
    Plane p = front;
    p.origin = front.origin + static_cast<double>(k) * step;
    return p;
  }
  const std::size_t segments = keys.size() - 1;
  const double s = slices <= 1 ? 0.0 : static_cast<double>(k) * static_cast<double>(segments) / (slices - 1);
  std::size_t seg = static_cast<std::size_t>(std::floor(s));
  if (seg >= segments) seg = segments - 1;
  const double f = s - static_cast<double>(seg);
  const Plane& a = keys[seg];
  const Plane& b = keys[seg + 1];
  Plane p;
  if (options.mode == SliceMode::Parallel) {
    p = front;
    p.origin = a.origin + f * (b.origin - a.origin);
  } else {
    p = options.axes == AxesInterpolation::Slerp ? slerp_plane(a, b, f) : lerp_plane(a, b, f);
  }
  if (options.constrain_t) {
    // Thesis 5.4.4: the planes advance along the STV's t axis, not their normal.
    p.origin.x = front.origin.x;
    p.origin.y = front.origin.y;
  }
  return p;
}

Result<std::vector<Plane>> make_slices(const std::vector<Plane>& keys, const SliceOptions& options) {
  if (keys.empty()) return bad_input("no planes given (use --planes FILE or --front)");
  if (options.slices < 0) return bad_input("--slices must be at least 1");
  if (options.mode == SliceMode::Explicit) {
    if (options.slices != 0 && static_cast<std::size_t>(options.slices) != keys.size()) {
      return bad_input("--slices " + std::to_string(options.slices) +
                       " with --mode explicit, which makes one frame per plane (" + std::to_string(keys.size()) +
                       "); use --mode parallel or interpolate");
    }
    return keys;
  }
  if (options.mode == SliceMode::Interpolate && keys.size() < 2) {
    return bad_input("--mode interpolate needs a front and a back plane (give --back or a file with 2+ planes)");
  }
  int slices = options.slices;
  if (slices == 0) {
    if (keys.size() < 2) return bad_input("--mode parallel with a single plane needs --slices N");
    // Normal speed: one slice per frame between the front and the back.
    const double span = std::fabs(keys.back().origin.z - keys.front().origin.z);
    slices = static_cast<int>(std::lround(span)) + 1;
    if (slices < 2) slices = 2;
  }
  if (slices > 10000000) return bad_input("--slices " + std::to_string(slices) + " is too many");

  std::vector<Plane> out;
  out.reserve(static_cast<std::size_t>(slices));
  for (int k = 0; k < slices; ++k) out.push_back(slice_plane(keys, options, slices, k));
  return out;
}

}  // namespace stfx
