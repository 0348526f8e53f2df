// The shear-warp factorisation (Lacroute & Levoy 1994) of a board view, and
// the per-slice geometry the compositing loops share (internal to the board
// model).
//
// Parallel projection: with the principal axis c (the largest component of
// the viewing direction f) and the slice axes a and b, the ray through
// base-plane pixel (i, j) crosses slice k at
//   (a, b) = (i + u0 + k sa, j + v0 + k sb),  sa = f_a / f_c, sb = f_b / f_c,
// so within one slice every base-plane pixel has the same bilinear weights
// (those of the slice's fractional offset), and the base plane's rows are
// composited from two voxel rows of each slice. The warp from the image to
// the base plane is affine.
//
// Perspective (Lacroute's extension): the eye e; the base plane is the
// slice c_ref farthest from the eye; the ray through base-plane pixel (i, j)
// crosses slice k at
//   (a, b) = e_ab + ((i, j) + (u0, v0) - e_ab) s_k,  s_k = (k - e_c) / (c_ref - e_c) <= 1,
// a scaled and sheared slice: the weights change along a row (not down it),
// and the warp is projective. Opacity is corrected for the slice distance of
// the central ray.
//
// Samples follow the ray caster's rules: a position outside [-0.5, n - 0.5]
// on an axis is no sample; inside, the neighbourhood is clamped at the
// edges.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "volumepro/board_memory.h"

namespace stfx::volumepro {

struct Factor {
  int c = 2;  // principal axis (board voxel axes: 0 x, 1 y, 2 t)
  int a = 0;  // base-plane i axis
  int b = 1;  // base-plane j axis
  int layout = 0;
  int na = 0, nb = 0, nc = 0;
  bool perspective = false;
  double sa = 0, sb = 0;                    // parallel shear per slice
  double u0 = 0, v0 = 0;                    // base-plane origin
  double ea = 0, eb = 0, ec = 0, cref = 0;  // perspective
  int width = 0;
  int height = 0;
  int k_first = 0;  // front to back
  int k_step = 1;
  double path = 1;  // world distance between slices along the (central) ray
  std::array<double, 9> warp{};
};

Result<Factor> factorise(const ViewTransform& view, int nx, int ny, int nt);

// floor for positions well inside the int range (no libm call on baseline x86-64).
inline int floor_int(double x) {
  const int i = static_cast<int>(x);
  return x < i ? i - 1 : i;
}

// Integer part and fraction; a fraction within 1e-9 of 0 or 1 is snapped
// (axis views are exact).
inline void split(double position, int& index, float& fraction) {
  int i = floor_int(position);
  double f = position - i;
  if (f < 1e-9) f = 0;
  if (f > 1 - 1e-9) {
    f = 0;
    i += 1;
  }
  index = i;
  fraction = static_cast<float>(f);
}

// Slice k's voxel position along a of base-plane pixel i: slope * i + offset.
struct Columns {
  double slope = 1;
  double offset = 0;
  [[nodiscard]] double at(int i) const { return slope * i + offset; }
};

inline double slice_scale(const Factor& f, int k) {
  return f.perspective ? (k - f.ec) / (f.cref - f.ec) : 1.0;
}

inline Columns slice_columns(const Factor& f, int k) {
  if (!f.perspective) return {1.0, f.u0 + k * f.sa};
  const double s = slice_scale(f, k);
  return {s, f.ea + (f.u0 - f.ea) * s};
}

// The voxel rows of slice k that base-plane row j reads: r0 with weight
// 1 - fy, r1 with weight fy (clamped at the edges); false: no sample.
inline bool slice_rows(const Factor& f, int j, int k, int& r0, int& r1, float& fy) {
  const double position = f.perspective ? f.eb + (j + f.v0 - f.eb) * slice_scale(f, k) : j + f.v0 + k * f.sb;
  if (position < -0.5 || position > f.nb - 0.5) return false;
  int row = 0;
  split(position, row, fy);
  r0 = std::max(row, 0);
  r1 = std::min(row + 1, f.nb - 1);
  if (fy == 0) r1 = r0;
  return true;
}

// The pixels of a row whose position along a is a sample: [lo, hi].
inline void valid_pixels(const Factor& f, const Columns& columns, int& lo, int& hi) {
  lo = std::max(0, static_cast<int>(std::ceil((-0.5 - columns.offset) / columns.slope - 1e-9)));
  hi = std::min(f.width - 1, static_cast<int>(std::floor((f.na - 0.5 - columns.offset) / columns.slope + 1e-9)));
}

// One slice as base-plane row j sees it.
struct SliceRow {
  int r0 = 0;  // voxel rows, weights 1 - fy and fy (r1 == r0 when fy == 0)
  int r1 = 0;
  float fy = 0;
  double b = 0;  // the row position (sample coordinate along b)
  Columns columns;
  int lo = 0;  // pixels whose position along a is a sample
  int hi = -1;
  int shift = 0;  // parallel: pixel i reads voxels i + shift (1 - fx) and i + shift + 1 (fx)
  float fx = 0;
};

// The per-slice constants of a view, computed once per render (parallel:
// everything but the row; perspective: the columns).
class SliceTable {
 public:
  explicit SliceTable(const Factor& f) : f_(f), slices_(static_cast<std::size_t>(f.nc)) {
    for (int k = 0; k < f.nc; ++k) {
      Slice& s = slices_[static_cast<std::size_t>(k)];
      s.columns = slice_columns(f, k);
      valid_pixels(f, s.columns, s.lo, s.hi);
      if (f.perspective) continue;
      split(s.columns.offset, s.shift, s.fx);
      split(f.v0 + k * f.sb, s.row_shift, s.fy);
      s.j_lo = static_cast<int>(std::ceil(-0.5 - (s.row_shift + static_cast<double>(s.fy))));
      s.j_hi = static_cast<int>(std::floor(f.nb - 0.5 - (s.row_shift + static_cast<double>(s.fy))));
    }
  }

  // False: base-plane row j has no sample in slice k.
  bool row(int j, int k, SliceRow& out) const {
    const Slice& s = slices_[static_cast<std::size_t>(k)];
    if (s.lo > s.hi) return false;
    out.columns = s.columns;
    out.lo = s.lo;
    out.hi = s.hi;
    if (f_.perspective) {
      if (!slice_rows(f_, j, k, out.r0, out.r1, out.fy)) return false;
      out.b = f_.eb + (j + f_.v0 - f_.eb) * slice_scale(f_, k);
      out.shift = 0;
      out.fx = 0;
      return true;
    }
    if (j < s.j_lo || j > s.j_hi) return false;
    const int row = j + s.row_shift;
    out.fy = s.fy;
    out.r0 = std::max(row, 0);
    out.r1 = s.fy == 0 ? out.r0 : std::min(row + 1, f_.nb - 1);
    out.b = row + static_cast<double>(s.fy);
    out.shift = s.shift;
    out.fx = s.fx;
    return true;
  }

 private:
  struct Slice {
    Columns columns;
    int lo = 0;
    int hi = -1;
    int shift = 0;
    float fx = 0;
    int row_shift = 0;
    float fy = 0;
    int j_lo = 0;
    int j_hi = -1;
  };
  const Factor& f_;
  std::vector<Slice> slices_;
};

// Where the encoding and the fields keep line (k, b) of the principal axis.
struct LineSlot {
  int slot;
  int line;
};
inline LineSlot line_slot(const BoardMemory& m, const Factor& f, int k, int b) {
  return f.c == 2 ? LineSlot{m.slot_of(k), b} : LineSlot{m.slot_of(b), k};
}

// The voxel's board coordinates (x, y, t) from (a, b, c).
inline glm::dvec3 board_point(const Factor& f, double a, double b, double c) {
  glm::dvec3 p{0};
  p[f.a] = a;
  p[f.b] = b;
  p[f.c] = c;
  return p;
}

// Cut-plane weight at signed distance d.
inline double cut_weight(const CutPlane& cut, double d) {
  double w = 0;
  if (d >= cut.distance && d <= cut.distance + cut.thickness) {
    w = 1;
  } else if (cut.falloff > 0) {
    const double outside = d < cut.distance ? cut.distance - d : d - cut.distance - cut.thickness;
    w = std::max(0.0, 1 - outside / cut.falloff);
  }
  return cut.exclude ? 1 - w : w;
}

void composite_base_plane(const BoardMemory& m, const Factor& f, const RenderParams& params, int threads,
                          BasePlane& base);
void extremum_base_plane(const BoardMemory& m, const Factor& f, const RenderParams& params, int threads,
                         BasePlane& base);

}  // namespace stfx::volumepro
