#include "geometry/surface_grid.h"

#include <algorithm>
#include <cmath>

#include <glm/vec4.hpp>

#include "geometry/spline_basis.h"
#include "geometry/spline_rows.h"

namespace stfx {

void SurfaceGrid::allocate(int w, int h) {
  width = w;
  height = h;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  x.assign(n, kNoPoint);
  y.assign(n, 0);
  t.assign(n, 0);
}

PointMap PointMap::component(int sx, int sy) {
  PointMap map;
  map.scale = glm::dvec3(1.0 / sx, 1.0 / sy, 1.0);  // exact for 1 and 2
  map.shift = glm::dvec3(-(sx - 1) / 2.0 / sx, -(sy - 1) / 2.0 / sy, 0.0);
  return map;
}

Plane PointMap::operator()(const Plane& plane) const {
  return plane_from_axes((*this)(plane.origin), plane.u * scale, plane.v * scale);
}

std::optional<glm::dvec3> SurfaceGrid::point(int i, int j) const {
  const std::size_t k = index(i, j);
  if (x[k] == kNoPoint) return std::nullopt;
  return glm::dvec3(x[k], y[k], t[k]) / kGridOne;
}

namespace {

// The most control points along one axis of a spline (a row's curve is
// evaluated on the stack).
constexpr int kMaxNet = 1024;

// Triangle `tri`'s barycentric weights at (u, v), or false outside it.
bool barycentric(const MeshSurface& mesh, const std::array<int, 3>& tri, double u, double v, double& wa, double& wb,
                 double& wc) {
  const glm::dvec2 a = mesh.uvs[static_cast<std::size_t>(tri[0])];
  const glm::dvec2 b = mesh.uvs[static_cast<std::size_t>(tri[1])];
  const glm::dvec2 c = mesh.uvs[static_cast<std::size_t>(tri[2])];
  const double area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
  if (area == 0.0) return false;
  wb = ((u - a.x) * (c.y - a.y) - (c.x - a.x) * (v - a.y)) / area;
  wc = ((b.x - a.x) * (v - a.y) - (u - a.x) * (b.y - a.y)) / area;
  wa = 1.0 - wb - wc;
  constexpr double kEdge = -1e-12;  // as evaluate(): shared edges are covered
  return wa >= kEdge && wb >= kEdge && wc >= kEdge;
}

}  // namespace

Result<PreparedSurface> PreparedSurface::prepare(const Surface& surface, const VolumeExtent& extent, int width,
                                                 int height, double du, double dv) {
  PreparedSurface p;
  p.du_ = du > 0.0 ? du : 1.0 / width;
  p.dv_ = dv > 0.0 ? dv : 1.0 / height;
  const auto pixel_u = [&p](int i, int /*size*/) { return (i + 0.5) * p.du_; };
  const auto pixel_v = [&p](int j, int /*size*/) { return (j + 0.5) * p.dv_; };
  p.surface_ = &surface;
  p.extent_ = extent;
  p.width_ = width;
  p.height_ = height;
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  switch (surface.kind) {
    case SurfaceKind::Plane:
    case SurfaceKind::Quadric:
      break;
    case SurfaceKind::Heightfield: {
      // m does not change with t_black and t_white (a live piece animates
      // those): evaluated once per grid size.
      p.field_.resize(pixels);
      const Surface flat = [&] {
        Surface s = surface;
        s.heightfield.t_black = 0.0;
        s.heightfield.t_white = 1.0;
        return s;
      }();
      for (int j = 0; j < height; ++j) {
        for (int i = 0; i < width; ++i) {
          const auto point = evaluate(flat, extent, pixel_u(i, width), pixel_v(j, height));
          p.field_[static_cast<std::size_t>(j) * width + i] = point ? point->z : std::nan("");
        }
      }
      break;
    }
    case SurfaceKind::Bezier:
    case SurfaceKind::Nurbs: {
      const SplineSurface& s = surface.spline;
      if (s.columns > kMaxNet || s.rows > kMaxNet || s.degree_u > spline::kMaxDegree ||
          s.degree_v > spline::kMaxDegree) {
        return bad_input("surface: a control net of at most " + std::to_string(kMaxNet) + " x " +
                         std::to_string(kMaxNet) + " points of degree at most " + std::to_string(spline::kMaxDegree));
      }
      p.span_u_.resize(static_cast<std::size_t>(width));
      p.basis_u_.resize(static_cast<std::size_t>(width) * (s.degree_u + 1));
      for (int i = 0; i < width; ++i) {
        const double u = pixel_u(i, width);
        p.span_u_[i] = spline::find_span(s.knots_u, s.columns, s.degree_u, u);
        spline::basis(s.knots_u, p.span_u_[i], s.degree_u, u,
                      &p.basis_u_[static_cast<std::size_t>(i) * (s.degree_u + 1)]);
      }
      // By basis function, and the runs of pixels sharing a span: the
      // vectorised row (spline_row_to_grid).
      p.basis_columns_.resize(p.basis_u_.size());
      for (int i = 0; i < width; ++i) {
        for (int a = 0; a <= s.degree_u; ++a) {
          p.basis_columns_[static_cast<std::size_t>(a) * width + i] =
              p.basis_u_[static_cast<std::size_t>(i) * (s.degree_u + 1) + a];
        }
        if (p.span_runs_.empty() || p.span_runs_.back().first != p.span_u_[i] - s.degree_u) {
          p.span_runs_.push_back({i, i + 1, p.span_u_[i] - s.degree_u});
        } else {
          p.span_runs_.back().to = i + 1;
        }
      }
      p.span_v_.resize(static_cast<std::size_t>(height));
      p.basis_v_.resize(static_cast<std::size_t>(height) * (s.degree_v + 1));
      for (int j = 0; j < height; ++j) {
        const double v = pixel_v(j, height);
        p.span_v_[j] = spline::find_span(s.knots_v, s.rows, s.degree_v, v);
        spline::basis(s.knots_v, p.span_v_[j], s.degree_v, v,
                      &p.basis_v_[static_cast<std::size_t>(j) * (s.degree_v + 1)]);
      }
      break;
    }
    case SurfaceKind::Mesh: {
      // Each triangle's pixels, in triangle order: the first that covers a
      // pixel owns it, as evaluate() finds it.
      const MeshSurface& mesh = surface.mesh;
      p.triangle_.assign(pixels, -1);
      for (std::size_t n = 0; n < mesh.triangles.size(); ++n) {
        const auto& tri = mesh.triangles[n];
        double lo_u = 1e300, hi_u = -1e300, lo_v = 1e300, hi_v = -1e300;
        for (int corner : tri) {
          const glm::dvec2 uv = mesh.uvs[static_cast<std::size_t>(corner)];
          lo_u = std::min(lo_u, uv.x);
          hi_u = std::max(hi_u, uv.x);
          lo_v = std::min(lo_v, uv.y);
          hi_v = std::max(hi_v, uv.y);
        }
        // Pixel centres (i + 0.5) / W inside [lo, hi], one pixel of margin.
        const int i0 = std::max(0, static_cast<int>(std::floor(lo_u / p.du_ - 0.5)) - 1);
        const int i1 = std::min(width - 1, static_cast<int>(std::ceil(hi_u / p.du_ - 0.5)) + 1);
        const int j0 = std::max(0, static_cast<int>(std::floor(lo_v / p.dv_ - 0.5)) - 1);
        const int j1 = std::min(height - 1, static_cast<int>(std::ceil(hi_v / p.dv_ - 0.5)) + 1);
        for (int j = j0; j <= j1; ++j) {
          for (int i = i0; i <= i1; ++i) {
            std::int32_t& owner = p.triangle_[static_cast<std::size_t>(j) * width + i];
            double wa = 0, wb = 0, wc = 0;
            if (owner < 0 && barycentric(mesh, tri, pixel_u(i, width), pixel_v(j, height), wa, wb, wc)) {
              owner = static_cast<std::int32_t>(n);
            }
          }
        }
      }
      break;
    }
  }
  return p;
}

namespace {

// Whether every point of a row lies well inside the grid's limit, from the
// row's curve points alone: each pixel's point is a convex combination of
// them (B-spline bases are >= 0 and sum to 1; a rational row's coefficients
// n w / sum(n w) too, when every weight sum is > 0), and the map is affine.
// One voxel of margin covers the rounding of the sums.
bool curve_inside(const double* cx, const double* cy, const double* cz, const double* cw, int columns,
                  const PointMap& map) {
  constexpr double kInner = kGridLimit - 1.0;
  for (int c = 0; c < columns; ++c) {
    const double w = cw != nullptr ? cw[c] : 1.0;
    if (!(w > 0.0)) return false;
    const glm::dvec3 p = map(glm::dvec3(cx[c], cy[c], cz[c]) / w);
    if (!(std::abs(p.x) < kInner && std::abs(p.y) < kInner && std::abs(p.z) < kInner)) return false;
  }
  return true;
}

}  // namespace

void PreparedSurface::spline_row_to_grid(int j, const PointMap& map, std::int32_t* x, std::int32_t* y,
                                         std::int32_t* t) const {
  const SplineSurface& s = surface_->spline;
  const int p = s.degree_u;
  const int q = s.degree_v;
  const double* nv = &basis_v_[static_cast<std::size_t>(j) * (q + 1)];
  const int sv = span_v_[j];
  const bool rational = !s.weights.empty();
  double cx[kMaxNet], cy[kMaxNet], cz[kMaxNet], cw[kMaxNet];
  for (int c = 0; c < s.columns; ++c) {
    double sx = 0, sy = 0, sz = 0, sw = 0;
    for (int b = 0; b <= q; ++b) {
      const std::size_t k = static_cast<std::size_t>(sv - q + b) * s.columns + c;
      const double w = rational ? s.weights[k] : 1.0;
      sx += nv[b] * (w * s.points[k].x);
      sy += nv[b] * (w * s.points[k].y);
      sz += nv[b] * (w * s.points[k].z);
      sw += nv[b] * w;
    }
    cx[c] = sx, cy[c] = sy, cz[c] = sz, cw[c] = sw;
  }
  spline_rows::Run run;
  run.inside = curve_inside(cx, cy, cz, rational ? cw : nullptr, s.columns, map);
  run.basis = basis_columns_.data();
  run.width = width_;
  run.set_map({map.scale.x, map.scale.y, map.scale.z}, {map.shift.x, map.shift.y, map.shift.z});
  run.degree = p;
  run.rational = rational;
  run.x = x, run.y = y, run.t = t;
  for (const SpanRun& span : span_runs_) {
    run.cx = cx + span.first, run.cy = cy + span.first, run.cz = cz + span.first, run.cw = cw + span.first;
    run.from = span.from;
    run.to = span.to;
    spline_rows::fill_run(run);
  }
}

void PreparedSurface::row(int j, glm::dvec3* out, std::uint8_t* has) const {
  const Surface& surface = *surface_;
  const double v = (j + 0.5) * dv_;
  const auto pixel_u = [this](int i, int /*size*/) { return (i + 0.5) * du_; };
  switch (surface.kind) {
    case SurfaceKind::Plane:
    case SurfaceKind::Quadric:
      for (int i = 0; i < width_; ++i) {
        const auto point = evaluate(surface, extent_, pixel_u(i, width_), v);
        has[i] = point ? 1 : 0;
        out[i] = point.value_or(glm::dvec3(0.0));
      }
      return;
    case SurfaceKind::Heightfield: {
      const HeightfieldSurface& h = surface.heightfield;
      const double* m = &field_[static_cast<std::size_t>(j) * width_];
      const double y = v * extent_.height - 0.5;
      for (int i = 0; i < width_; ++i) {
        const double t = h.t_black + (h.t_white - h.t_black) * m[i];
        has[i] = std::isfinite(t) ? 1 : 0;
        out[i] = glm::dvec3(pixel_u(i, width_) * extent_.width - 0.5, y, has[i] ? t : 0.0);
      }
      return;
    }
    case SurfaceKind::Bezier:
    case SurfaceKind::Nurbs: {
      // The row's curve first (the net's columns blended along v), then
      // each pixel blends degree_u + 1 of its points: (p + 1) multiply-adds
      // a pixel instead of (p + 1) (q + 1).
      const SplineSurface& s = surface.spline;
      const int p = s.degree_u;
      const int q = s.degree_v;
      const double* nv = &basis_v_[static_cast<std::size_t>(j) * (q + 1)];
      const int sv = span_v_[j];
      glm::dvec4 curve[kMaxNet];
      for (int c = 0; c < s.columns; ++c) {
        glm::dvec4 sum(0.0);
        for (int b = 0; b <= q; ++b) {
          const std::size_t k = static_cast<std::size_t>(sv - q + b) * s.columns + c;
          const double w = s.weights.empty() ? 1.0 : s.weights[k];
          sum += nv[b] * glm::dvec4(w * s.points[k], w);
        }
        curve[c] = sum;
      }
      const bool rational = !s.weights.empty();
      for (int i = 0; i < width_; ++i) {
        const double* nu = &basis_u_[static_cast<std::size_t>(i) * (p + 1)];
        const int first = span_u_[i] - p;
        glm::dvec4 sum(0.0);
        for (int a = 0; a <= p; ++a) sum += nu[a] * curve[first + a];
        if (!rational) {  // the basis sums to 1: no division
          has[i] = 1;
          out[i] = glm::dvec3(sum);
          continue;
        }
        has[i] = sum.w != 0.0 ? 1 : 0;
        out[i] = has[i] ? glm::dvec3(sum) / sum.w : glm::dvec3(0.0);
      }
      return;
    }
    case SurfaceKind::Mesh: {
      const MeshSurface& mesh = surface.mesh;
      const std::int32_t* owner = &triangle_[static_cast<std::size_t>(j) * width_];
      for (int i = 0; i < width_; ++i) {
        has[i] = 0;
        out[i] = glm::dvec3(0.0);
        if (owner[i] < 0) continue;
        const auto& tri = mesh.triangles[static_cast<std::size_t>(owner[i])];
        double wa = 0, wb = 0, wc = 0;
        barycentric(mesh, tri, pixel_u(i, width_), v, wa, wb, wc);
        has[i] = 1;
        out[i] = wa * mesh.positions[static_cast<std::size_t>(tri[0])] +
                 wb * mesh.positions[static_cast<std::size_t>(tri[1])] +
                 wc * mesh.positions[static_cast<std::size_t>(tri[2])];
      }
      return;
    }
  }
}

}  // namespace stfx
