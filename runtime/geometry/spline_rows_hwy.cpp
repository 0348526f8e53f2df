// The spline grid rows of spline_rows.h on every Highway target. A vector
// is that many consecutive pixels of one run; the run's tail, fewer than a
// vector, takes the scalar code (the same numbers).
#include <cmath>
#include <cstdint>

#include <hwy/targets.h>

#include "geometry/spline_rows.h"
#include "geometry/surface_grid.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "geometry/spline_rows_hwy.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace stfx::spline_rows::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

#if HWY_HAVE_FLOAT64
using DF = hn::ScalableTag<double>;
using DI = hn::Rebind<std::int32_t, DF>;

// The grid numbers of pixels i .. i + lanes - 1 where all three axes are
// inside the limit, the background's elsewhere. Checked: the limit is
// tested per pixel (Run::inside says when it need not be).
template <int Degree, bool Rational, bool Checked>
HWY_INLINE void fill_vector(const Run& r, int i) {
  const DF d;
  const DI di;
  const auto load = [&](const double* at) HWY_ATTR __attribute__((always_inline)) {
    return hn::LoadU(d, at);
  };
  // The sums start from the first term (0 + a is a: the same numbers).
  const int degree = Degree >= 0 ? Degree : r.degree;
  auto n = load(r.basis + i);
  auto sx = hn::Mul(n, hn::Set(d, r.cx[0]));
  auto sy = hn::Mul(n, hn::Set(d, r.cy[0]));
  auto sz = hn::Mul(n, hn::Set(d, r.cz[0]));
  auto sw = Rational ? hn::Mul(n, hn::Set(d, r.cw[0])) : n;
  for (int k = 1; k <= degree; ++k) {
    n = load(r.basis + static_cast<std::size_t>(k) * r.width + i);
    sx = hn::Add(sx, hn::Mul(n, hn::Set(d, r.cx[k])));
    sy = hn::Add(sy, hn::Mul(n, hn::Set(d, r.cy[k])));
    sz = hn::Add(sz, hn::Mul(n, hn::Set(d, r.cz[k])));
    if (Rational) sw = hn::Add(sw, hn::Mul(n, hn::Set(d, r.cw[k])));
  }
  if (Rational) {
    const auto inverse = hn::Div(hn::Set(d, 1.0), sw);
    sx = hn::Mul(sx, inverse);
    sy = hn::Mul(sy, inverse);
    sz = hn::Mul(sz, inverse);
  }
  auto inside = hn::FirstN(d, hn::Lanes(d));
  if (Checked) {
    const auto limit = hn::Set(d, kGridLimit);
    const auto within = [&](hn::Vec<DF> v, int axis) HWY_ATTR __attribute__((always_inline)) {
      return hn::Lt(hn::Abs(hn::Add(hn::Mul(v, hn::Set(d, r.scale[axis])), hn::Set(d, r.shift[axis]))), limit);
    };
    inside = hn::And(hn::And(within(sx, 0), within(sy, 1)), within(sz, 2));
  }
  const auto units = [&](hn::Vec<DF> v, int axis, double outside) HWY_ATTR __attribute__((always_inline)) {
    const auto rounded = hn::Floor(hn::Add(hn::Mul(v, hn::Set(d, r.grid_scale[axis])), hn::Set(d, r.grid_shift[axis])));
    if (!Checked) return hn::DemoteTo(di, rounded);
    return hn::DemoteTo(di, hn::IfThenElse(inside, rounded, hn::Set(d, outside)));
  };
  const auto store = [&](hn::Vec<DI> v, std::int32_t * at) HWY_ATTR __attribute__((always_inline)) {
    hn::StoreU(v, di, at);
  };
  store(units(sx, 0, static_cast<double>(kNoPoint)), r.x + i);
  store(units(sy, 1, 0.0), r.y + i);
  store(units(sz, 2, 0.0), r.t + i);
}

template <int Degree, bool Rational>
HWY_INLINE void fill_lanes(const Run& r) {
  const std::size_t n = hn::Lanes(DF());
  int i = r.from;
  if (r.inside) {
    for (; i + static_cast<int>(n) <= r.to; i += static_cast<int>(n)) fill_vector<Degree, Rational, false>(r, i);
  } else {
    for (; i + static_cast<int>(n) <= r.to; i += static_cast<int>(n)) fill_vector<Degree, Rational, true>(r, i);
  }
  // The tail in the scalar code, which computes each pixel as a lane does
  // (masked loads may read past the run on some targets).
  if (i < r.to) {
    Run tail = r;
    tail.from = i;
    fill_run_scalar(tail);
  }
}

void FillRun(const Run& r) {
  // The usual degrees with the degree a constant (the loop unrolled).
  switch (r.degree * 2 + (r.rational ? 1 : 0)) {
    case 2:
      return fill_lanes<1, false>(r);
    case 3:
      return fill_lanes<1, true>(r);
    case 4:
      return fill_lanes<2, false>(r);
    case 5:
      return fill_lanes<2, true>(r);
    case 6:
      return fill_lanes<3, false>(r);
    case 7:
      return fill_lanes<3, true>(r);
    default:
      return r.rational ? fill_lanes<-1, true>(r) : fill_lanes<-1, false>(r);
  }
}
#else
// Without double vectors (32-bit ARM): the scalar code.
void FillRun(const Run& r) {
  fill_run_scalar(r);
}
#endif

std::int64_t CompiledTarget() {
  return HWY_TARGET;
}

}  // namespace stfx::spline_rows::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace stfx::spline_rows {

HWY_EXPORT(FillRun);
HWY_EXPORT(CompiledTarget);

void fill_run_scalar(const Run& r) {
  for (int i = r.from; i < r.to; ++i) {
    double n = r.basis[i];
    double sx = n * r.cx[0];
    double sy = n * r.cy[0];
    double sz = n * r.cz[0];
    double sw = r.rational ? n * r.cw[0] : n;
    for (int k = 1; k <= r.degree; ++k) {
      n = r.basis[static_cast<std::size_t>(k) * r.width + i];
      sx += n * r.cx[k];
      sy += n * r.cy[k];
      sz += n * r.cz[k];
      if (r.rational) sw += n * r.cw[k];
    }
    if (r.rational) {
      const double inverse = 1.0 / sw;
      sx *= inverse;
      sy *= inverse;
      sz *= inverse;
    }
    const auto within = [&](double v, int axis) { return std::abs(v * r.scale[axis] + r.shift[axis]) < kGridLimit; };
    const bool inside = within(sx, 0) && within(sy, 1) && within(sz, 2);
    const auto units = [&](double v, int axis) {
      return static_cast<std::int32_t>(std::floor(v * r.grid_scale[axis] + r.grid_shift[axis]));
    };
    r.x[i] = inside ? units(sx, 0) : kNoPoint;
    r.y[i] = inside ? units(sy, 1) : 0;
    r.t[i] = inside ? units(sz, 2) : 0;
  }
}

void fill_run(const Run& r) {
  if (r.degree > kMaxVectorDegree) return fill_run_scalar(r);
  HWY_DYNAMIC_DISPATCH(FillRun)(r);
}

const char* fill_run_target() {
  return hwy::TargetName(HWY_DYNAMIC_DISPATCH(CompiledTarget)());
}

}  // namespace stfx::spline_rows
#endif
