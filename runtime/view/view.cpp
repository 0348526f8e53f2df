#include "view/view.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace stfx {

namespace {

// cos and sin of degrees, exact at multiples of 90 (so axis views are exact).
void cos_sin_degrees(double degrees, double& c, double& s) {
  const double reduced = std::fmod(degrees, 360.0);
  if (reduced == std::floor(reduced) && std::fmod(reduced, 90.0) == 0.0) {
    const int quadrant = ((static_cast<int>(reduced) / 90) % 4 + 4) % 4;
    constexpr double kCos[] = {1, 0, -1, 0};
    constexpr double kSin[] = {0, 1, 0, -1};
    c = kCos[quadrant];
    s = kSin[quadrant];
    return;
  }
  const double radians = reduced * std::numbers::pi / 180.0;
  c = std::cos(radians);
  s = std::sin(radians);
}

// Ry(azimuth) * Rx(elevation) applied to v (see view.h for the senses).
glm::dvec3 rotate(const glm::dvec3& v, double ca, double sa, double ce, double se) {
  const glm::dvec3 e{v.x, v.y * ce + v.z * se, -v.y * se + v.z * ce};
  return {e.x * ca + e.z * sa, e.y, -e.x * sa + e.z * ca};
}

bool finite_or_unset(double value) {
  return std::isnan(value) || std::isfinite(value);
}

using Polygon = std::vector<glm::dvec3>;

// Keeps the part of `polygon` where sign * (p[axis] - bound) <= 0.
Polygon clip(const Polygon& polygon, int axis, double bound, double sign) {
  Polygon out;
  const auto inside = [&](const glm::dvec3& p) { return sign * (p[axis] - bound) <= 0; };
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const glm::dvec3& a = polygon[k];
    const glm::dvec3& b = polygon[(k + 1) % polygon.size()];
    const bool in_a = inside(a);
    const bool in_b = inside(b);
    if (in_a) out.push_back(a);
    if (in_a != in_b) {
      const double f = (bound - a[axis]) / (b[axis] - a[axis]);
      glm::dvec3 p = a + f * (b - a);
      p[axis] = bound;
      out.push_back(p);
    }
  }
  return out;
}

constexpr std::array<std::array<std::uint8_t, 3>, 6> kPlaneColours{{
    {255, 220, 0},
    {0, 220, 255},
    {255, 60, 200},
    {60, 255, 100},
    {255, 140, 0},
    {160, 120, 255},
}};

}  // namespace

Result<ViewMode> parse_view_mode(const std::string& text) {
  if (text == "composite") return ViewMode::Composite;
  if (text == "mip") return ViewMode::Mip;
  if (text == "minip") return ViewMode::MinIp;
  if (text == "iso") return ViewMode::Iso;
  return bad_input("--mode: '" + text + "' is not one of composite, mip, minip, iso");
}

const char* to_string(ViewMode mode) {
  switch (mode) {
    case ViewMode::Composite:
      return "composite";
    case ViewMode::Mip:
      return "mip";
    case ViewMode::MinIp:
      return "minip";
    case ViewMode::Iso:
      return "iso";
  }
  return "?";
}

Result<void> check_view_settings(const ViewSettings& s) {
  if (s.width < 0 || s.height < 0 || s.width > 32768 || s.height > 32768) {
    return bad_input("view size must be 1..32768 on each side");
  }
  if (!(s.step >= 0.05 && s.step <= 64)) return bad_input("view sample step must be in [0.05, 64] voxels");
  if (!(s.camera.zoom > 0 && s.camera.zoom <= 1000)) return bad_input("--zoom must be in (0, 1000]");
  if (!std::isfinite(s.camera.azimuth) || !std::isfinite(s.camera.elevation)) {
    return bad_input("--azimuth and --elevation must be finite numbers of degrees");
  }
  if (!finite_or_unset(s.threshold_min) || !finite_or_unset(s.threshold_max) || !finite_or_unset(s.threshold_range) ||
      !std::isfinite(s.iso)) {
    return bad_input("thresholds and --iso must be finite numbers");
  }
  if (!(s.range_half_width >= 0)) return bad_input("the threshold range half width must be >= 0");
  const TransferFunction& tf = s.transfer;
  if (!(tf.opacity_low <= tf.opacity_high) || !(tf.opacity_max >= 0 && tf.opacity_max <= 1)) {
    return bad_input("transfer function: need opacity_low <= opacity_high and opacity_max in [0, 1]");
  }
  if (s.plane_width < 0 || s.plane_height < 0 || s.threads < 0) {
    return bad_input("plane extent and thread count must not be negative");
  }
  return {};
}

ThresholdWindow threshold_window(const ViewSettings& s) {
  ThresholdWindow window;
  if (!std::isnan(s.threshold_min)) window.low = s.threshold_min;
  if (!std::isnan(s.threshold_max)) window.high = s.threshold_max;
  if (!std::isnan(s.threshold_range)) {
    window.low = std::max(window.low, s.threshold_range - s.range_half_width);
    window.high = std::min(window.high, s.threshold_range + s.range_half_width);
  }
  return window;
}

void ViewGeometry::ray(double px, double py, glm::dvec3& origin, glm::dvec3& direction) const {
  const glm::dvec3 point = screen_point(px, py);
  if (perspective) {
    origin = eye;
    direction = glm::normalize(point - eye);
  } else {
    origin = point;
    direction = forward;
  }
}

bool ViewGeometry::project(const glm::dvec3& point, double& px, double& py) const {
  double scale = 1;
  glm::dvec3 relative = point - centre;
  if (perspective) {
    relative = point - eye;
    const double depth = glm::dot(relative, forward);
    if (depth <= 1e-9) return false;
    scale = glm::length(centre - eye) / depth;
  }
  px = glm::dot(relative, right) * scale / spacing + 0.5 * width;
  py = glm::dot(relative, down) * scale / spacing + 0.5 * height;
  return true;
}

ViewGeometry view_geometry(const Camera& camera, int volume_width, int volume_height, int volume_depth, int width,
                           int height) {
  ViewGeometry g;
  g.width = width;
  g.height = height;
  g.centre = glm::dvec3(volume_width - 1, volume_height - 1, volume_depth - 1) * 0.5;
  double ca = 1, sa = 0, ce = 1, se = 0;
  cos_sin_degrees(camera.azimuth, ca, sa);
  cos_sin_degrees(camera.elevation, ce, se);
  g.right = rotate({1, 0, 0}, ca, sa, ce, se);
  g.down = rotate({0, 1, 0}, ca, sa, ce, se);
  g.forward = rotate({0, 0, 1}, ca, sa, ce, se);
  g.spacing =
      std::max(static_cast<double>(volume_width) / width, static_cast<double>(volume_height) / height) / camera.zoom;
  g.perspective = camera.perspective;
  const double diagonal = glm::length(glm::dvec3(volume_width, volume_height, volume_depth));
  g.eye = g.centre - (kPerspectiveDistance * diagonal) * g.forward;
  return g;
}

std::vector<ViewSegment> view_segments(const ViewSettings& settings, int volume_width, int volume_height,
                                       int volume_depth) {
  std::vector<ViewSegment> segments;
  const glm::dvec3 lo{-0.5};
  const glm::dvec3 hi = glm::dvec3(volume_width, volume_height, volume_depth) - 0.5;
  if (settings.outline) {
    const std::array<std::uint8_t, 3> white{235, 235, 235};
    for (int axis = 0; axis < 3; ++axis) {
      const int a1 = (axis + 1) % 3;
      const int a2 = (axis + 2) % 3;
      for (int corner = 0; corner < 4; ++corner) {
        glm::dvec3 p = lo;
        p[a1] = (corner & 1) != 0 ? hi[a1] : lo[a1];
        p[a2] = (corner & 2) != 0 ? hi[a2] : lo[a2];
        glm::dvec3 q = p;
        q[axis] = hi[axis];
        segments.push_back({p, q, white});
      }
    }
  }
  const double pw = settings.plane_width > 0 ? settings.plane_width : volume_width;
  const double ph = settings.plane_height > 0 ? settings.plane_height : volume_height;
  for (std::size_t k = 0; k < settings.planes.size(); ++k) {
    const Plane& plane = settings.planes[k];
    Polygon polygon{plane.origin, plane.origin + pw * plane.u, plane.origin + pw * plane.u + ph * plane.v,
                    plane.origin + ph * plane.v};
    for (int axis = 0; axis < 3 && !polygon.empty(); ++axis) {
      polygon = clip(polygon, axis, hi[axis], 1.0);
      if (!polygon.empty()) polygon = clip(polygon, axis, lo[axis], -1.0);
    }
    const auto colour = kPlaneColours[k % kPlaneColours.size()];
    for (std::size_t i = 0; polygon.size() >= 2 && i < polygon.size(); ++i) {
      segments.push_back({polygon[i], polygon[(i + 1) % polygon.size()], colour});
    }
  }
  // The extra lines, clipped to the box (Liang-Barsky).
  for (const ViewSegment& line : settings.lines) {
    double enter = 0.0;
    double leave = 1.0;
    const glm::dvec3 d = line.b - line.a;
    for (int axis = 0; axis < 3 && enter <= leave; ++axis) {
      for (const auto& [bound, sign] : {std::pair{lo[axis], -1.0}, std::pair{hi[axis], 1.0}}) {
        const double q = sign * (bound - line.a[axis]);
        const double p = sign * d[axis];
        if (p == 0.0) {
          if (q < 0.0) enter = 2.0;  // parallel and outside
        } else if (p > 0.0) {
          leave = std::min(leave, q / p);
        } else {
          enter = std::max(enter, q / p);
        }
      }
    }
    if (enter <= leave) segments.push_back({line.a + enter * d, line.a + leave * d, line.colour});
  }
  return segments;
}

std::array<std::uint8_t, 3> overlay_colour(std::size_t k) {
  return kPlaneColours[k % kPlaneColours.size()];
}

void draw_view_segments(const ViewGeometry& g, const std::vector<ViewSegment>& segments, Image& out) {
  for (const ViewSegment& segment : segments) {
    double ax = 0, ay = 0, bx = 0, by = 0;
    if (!g.project(segment.a, ax, ay) || !g.project(segment.b, bx, by)) continue;
    const double span = std::max(std::abs(bx - ax), std::abs(by - ay));
    if (!(span < 1e6)) continue;
    const int steps = std::max(1, static_cast<int>(std::ceil(span)));
    for (int k = 0; k <= steps; ++k) {
      const double f = static_cast<double>(k) / steps;
      const double x = std::floor(ax + (bx - ax) * f);
      const double y = std::floor(ay + (by - ay) * f);
      if (x < 0 || y < 0 || x >= out.layout.width || y >= out.layout.height) continue;
      std::uint8_t* px = out.row(static_cast<int>(y)) + 3 * static_cast<std::size_t>(x);
      px[0] = segment.colour[0];
      px[1] = segment.colour[1];
      px[2] = segment.colour[2];
    }
  }
}

}  // namespace stfx
