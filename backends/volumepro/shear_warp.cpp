// The factorisation of a view into shear and warp (shear_warp.h), the
// dispatch to the compositing loops, and the 2D warp of the base plane into
// the image.
#include "volumepro/shear_warp.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace stfx::volumepro {

namespace {

int thread_count(int requested) {
  return requested > 0 ? requested : std::max(1, omp_get_max_threads());
}

// lround clamped to 0..255 (the ray caster's rounding), without a libm call:
// floor(v + 0.5) is exact in double for a float v.
std::uint8_t to_byte(double value) {
  return static_cast<std::uint8_t>(floor_int(std::clamp(value, 0.0, 255.0) + 0.5));
}

}  // namespace

int principal_axis(const ViewTransform& view) {
  const glm::dvec3 f{std::abs(view.forward.x), std::abs(view.forward.y), std::abs(view.forward.z)};
  if (f.z >= f.x && f.z >= f.y) return 2;
  return f.y >= f.x ? 1 : 0;
}

Result<Factor> factorise(const ViewTransform& view, int nx, int ny, int nt) {
  Factor f;
  f.c = principal_axis(view);
  f.a = f.c == 0 ? 1 : 0;
  f.b = f.c == 2 ? 1 : 2;
  f.layout = layout_for_axis(f.c);
  const int n[3] = {nx, ny, nt};
  f.na = n[f.a];
  f.nb = n[f.b];
  f.nc = n[f.c];
  const glm::dvec3& d = view.forward;
  if (!(std::abs(d[f.c]) > 0) || !std::isfinite(d[f.c])) return bad_input("volumepro: the view has no direction");
  f.path = 1.0 / std::abs(d[f.c]);
  f.perspective = view.perspective;
  const glm::dvec3 r = view.right;
  const glm::dvec3 w = view.down;
  const glm::dvec3 o = view.origin;
  if (!f.perspective) {
    f.sa = d[f.a] / d[f.c];
    f.sb = d[f.b] / d[f.c];
    const double span = f.nc - 1;
    // Base-plane pixel i reaches the volume in some slice when i + u0 + k sa
    // is in [-0.5, na - 0.5] for a k in [0, nc - 1]: i in [0, width).
    f.u0 = std::ceil(-0.5 - std::max(0.0, f.sa * span));
    f.v0 = std::ceil(-0.5 - std::max(0.0, f.sb * span));
    f.width = static_cast<int>(std::floor(f.na - 0.5 - f.u0 - std::min(0.0, f.sa * span))) + 1;
    f.height = static_cast<int>(std::floor(f.nb - 0.5 - f.v0 - std::min(0.0, f.sb * span))) + 1;
    f.k_first = d[f.c] > 0 ? 0 : f.nc - 1;
    f.k_step = d[f.c] > 0 ? 1 : -1;
    // (i, j) = P_ab - P_c (sa, sb) - (u0, v0), P = o + x r + y w.
    f.warp = {r[f.a] - r[f.c] * f.sa,
              w[f.a] - w[f.c] * f.sa,
              o[f.a] - o[f.c] * f.sa - f.u0,
              r[f.b] - r[f.c] * f.sb,
              w[f.b] - w[f.c] * f.sb,
              o[f.b] - o[f.c] * f.sb - f.v0,
              0,
              0,
              1};
    return f;
  }
  const glm::dvec3& e = view.eye;
  f.ea = e[f.a];
  f.eb = e[f.b];
  f.ec = e[f.c];
  if (f.ec > -0.5 && f.ec < f.nc - 0.5) return bad_input("volumepro: the perspective eye is inside the volume");
  const bool ascending = f.ec <= -0.5;
  f.k_first = ascending ? 0 : f.nc - 1;
  f.k_step = ascending ? 1 : -1;
  f.cref = ascending ? f.nc - 1 : 0;
  // The box's corners seen from the eye on the base plane (slice cref).
  double lo_a = std::numeric_limits<double>::infinity(), hi_a = -lo_a, lo_b = lo_a, hi_b = -lo_a;
  for (int corner = 0; corner < 8; ++corner) {
    const double pa = (corner & 1) != 0 ? f.na - 0.5 : -0.5;
    const double pb = (corner & 2) != 0 ? f.nb - 0.5 : -0.5;
    const double pc = (corner & 4) != 0 ? f.nc - 0.5 : -0.5;
    const double s = (f.cref - f.ec) / (pc - f.ec);
    lo_a = std::min(lo_a, f.ea + (pa - f.ea) * s);
    hi_a = std::max(hi_a, f.ea + (pa - f.ea) * s);
    lo_b = std::min(lo_b, f.eb + (pb - f.eb) * s);
    hi_b = std::max(hi_b, f.eb + (pb - f.eb) * s);
  }
  f.u0 = std::floor(lo_a);
  f.v0 = std::floor(lo_b);
  f.width = static_cast<int>(std::ceil(hi_a - f.u0)) + 1;
  f.height = static_cast<int>(std::ceil(hi_b - f.v0)) + 1;
  if (f.width > 65536 || f.height > 65536) return bad_input("volumepro: the perspective base plane is too large");
  // D = P - e; (i, j) = (e_ab - (u0, v0)) + (cref - e_c) D_ab / D_c.
  const double depth = f.cref - f.ec;
  const double ka = f.ea - f.u0;
  const double kb = f.eb - f.v0;
  const glm::dvec3 q = o - e;
  f.warp = {ka * r[f.c] + depth * r[f.a],
            ka * w[f.c] + depth * w[f.a],
            ka * q[f.c] + depth * q[f.a],
            kb * r[f.c] + depth * r[f.b],
            kb * w[f.c] + depth * w[f.b],
            kb * q[f.c] + depth * q[f.b],
            r[f.c],
            w[f.c],
            q[f.c]};
  if (!ascending) {
    for (double& entry : f.warp) entry = -entry;  // w > 0 in front of the eye
  }
  return f;
}

Result<void> shear_warp(const BoardMemory& m, const RenderParams& params, int threads, BasePlane& base) {
  auto factor = factorise(params.view, m.nx, m.ny, m.count);
  if (!factor) return factor.error();
  const Factor& f = *factor;
  base.mode = params.mode;
  base.width = f.width;
  base.height = f.height;
  base.warp = f.warp;
  if (params.mode == RayMode::Composite) {
    base.channels = 4;
    base.pixels.assign(static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height) * 4, 0.0f);
    composite_base_plane(m, f, params, thread_count(threads), base);
  } else {
    base.channels = params.per_channel && m.channels >= 3 ? 3 : 1;
    const float none = params.mode == RayMode::Mip ? -1.0f : 256.0f;
    base.pixels.assign(static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height) *
                           static_cast<std::size_t>(base.channels),
                       none);
    extremum_base_plane(m, f, params, thread_count(threads), base);
  }
  return {};
}

namespace {

using V4 = float __attribute__((vector_size(16)));
using V4u = float __attribute__((vector_size(16), may_alias, aligned(4)));  // a load from float storage

inline V4 load4(const float* p) {
  return *reinterpret_cast<const V4u*>(p);
}

// Composite: premultiplied RGBA, zero outside the base plane, over the background.
[[gnu::always_inline]] inline void warp_composite_pixel(const BasePlane& base, int i, int j, float fi, float fj,
                                                        const V4& background, std::uint8_t* pixel) {
  const int bw = base.width;
  const int bh = base.height;
  V4 c{0, 0, 0, 0};
  if (i >= 0 && j >= 0 && i + 1 < bw && j + 1 < bh) {
    const float* p0 = base.pixels.data() +
                      4 * (static_cast<std::size_t>(j) * static_cast<std::size_t>(bw) + static_cast<std::size_t>(i));
    const float* p1 = p0 + 4 * static_cast<std::size_t>(bw);
    c = ((1 - fi) * (1 - fj)) * load4(p0) + (fi * (1 - fj)) * load4(p0 + 4) + ((1 - fi) * fj) * load4(p1) +
        (fi * fj) * load4(p1 + 4);
  } else {
    const float wx[2] = {1 - fi, fi};
    const float wy[2] = {1 - fj, fj};
    for (int dj = 0; dj < 2; ++dj) {
      for (int di = 0; di < 2; ++di) {
        const float weight = wx[di] * wy[dj];
        const int ii = i + di;
        const int jj = j + dj;
        if (weight == 0 || ii < 0 || jj < 0 || ii >= bw || jj >= bh) continue;
        c += weight * load4(base.pixels.data() + 4 * (static_cast<std::size_t>(jj) * static_cast<std::size_t>(bw) +
                                                      static_cast<std::size_t>(ii)));
      }
    }
  }
  const V4 result = c + (1 - c[3]) * background;
  pixel[0] = to_byte(result[0]);
  pixel[1] = to_byte(result[1]);
  pixel[2] = to_byte(result[2]);
}

// MIP / MinIP: the base-plane pixels that hold a sample, weighted; at
// least half the footprint must, else the background.
void warp_extremum_pixel(const BasePlane& base, int i, int j, float fi, float fj, std::uint8_t* pixel) {
  const int bw = base.width;
  const int bh = base.height;
  const int ch = base.channels;
  const bool mip = base.mode == RayMode::Mip;
  if (fi == 0 && fj == 0 && ch == 1 && i >= 0 && j >= 0) {  // on a base-plane pixel (axis views)
    const float value =
        base.pixels[static_cast<std::size_t>(j) * static_cast<std::size_t>(bw) + static_cast<std::size_t>(i)];
    if (mip ? value >= 0 : value <= 255) pixel[0] = pixel[1] = pixel[2] = to_byte(value);
    return;
  }
  if (ch == 1 && i >= 0 && j >= 0 && i + 1 < bw && j + 1 < bh) {  // the interior, all four samples found
    const float* p0 =
        base.pixels.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(bw) + static_cast<std::size_t>(i);
    const float* p1 = p0 + bw;
    if (mip ? std::min(std::min(p0[0], p0[1]), std::min(p1[0], p1[1])) >= 0
            : std::max(std::max(p0[0], p0[1]), std::max(p1[0], p1[1])) <= 255) {
      const float top = p0[0] + fi * (p0[1] - p0[0]);
      const float bottom = p1[0] + fi * (p1[1] - p1[0]);
      pixel[0] = pixel[1] = pixel[2] = to_byte(top + fj * (bottom - top));
      return;
    }
  }
  float sum[3] = {0, 0, 0};
  float found = 0;
  const float wx[2] = {1 - fi, fi};
  const float wy[2] = {1 - fj, fj};
  for (int dj = 0; dj < 2; ++dj) {
    for (int di = 0; di < 2; ++di) {
      const float weight = wx[di] * wy[dj];
      const int ii = i + di;
      const int jj = j + dj;
      if (weight == 0 || ii < 0 || jj < 0 || ii >= bw || jj >= bh) continue;
      const float* p = base.pixels.data() +
                       static_cast<std::size_t>(ch) *
                           (static_cast<std::size_t>(jj) * static_cast<std::size_t>(bw) + static_cast<std::size_t>(ii));
      if (mip ? p[0] < 0 : p[0] > 255) continue;
      for (int c = 0; c < ch; ++c) sum[c] += weight * p[c];
      found += weight;
    }
  }
  if (found < 0.5f) return;
  for (int c = 0; c < 3; ++c) pixel[c] = to_byte(sum[ch == 3 ? c : 0] / found);
}

}  // namespace

void warp_base_plane(const BasePlane& base, const RenderParams& params, int threads, Image& out) {
  const int width = params.view.width;
  const int height = params.view.height;
  out.allocate({width, height, 3});
  const std::array<double, 9>& w = base.warp;
  const auto& bg = params.background;
  const V4 background{static_cast<float>(bg[0]), static_cast<float>(bg[1]), static_cast<float>(bg[2]), 0};
  const bool composite = base.mode == RayMode::Composite;
  const bool affine = w[6] == 0 && w[7] == 0 && w[8] == 1;
  const double bw = base.width;
  const double bh = base.height;
#pragma omp parallel for schedule(static) num_threads(thread_count(threads))
  for (int py = 0; py < height; ++py) {
    std::uint8_t* row = out.row(py);
    const double y = py + 0.5;
    const double u_row = w[1] * y + w[2];
    const double v_row = w[4] * y + w[5];
    const double h_row = w[7] * y + w[8];
    for (int px = 0; px < width; ++px) {
      std::uint8_t* pixel = row + 3 * static_cast<std::size_t>(px);
      const double x = px + 0.5;
      double u = w[0] * x + u_row;
      double v = w[3] * x + v_row;
      if (!affine) {
        const double h = w[6] * x + h_row;
        u = h > 0 ? u / h : -2;
        v = h > 0 ? v / h : -2;
      }
      if (!(u > -1 && v > -1 && u < bw && v < bh)) {
        pixel[0] = bg[0];
        pixel[1] = bg[1];
        pixel[2] = bg[2];
        continue;
      }
      int i = 0, j = 0;
      float fi = 0, fj = 0;
      split(u, i, fi);  // snapped: axis views land on base-plane pixels exactly
      split(v, j, fj);
      if (composite) {
        warp_composite_pixel(base, i, j, fi, fj, background, pixel);
      } else {
        pixel[0] = bg[0];
        pixel[1] = bg[1];
        pixel[2] = bg[2];
        warp_extremum_pixel(base, i, j, fi, fj, pixel);
      }
    }
  }
}

}  // namespace stfx::volumepro
