// The live surface's per-frame work: spline rows straight into the grid
// (geometry/spline_rows.h) and the points' classes before sampling
// (kernels::classify_points). Every portable SIMD target must give the
// scalar code's numbers (degrees 1 to 5, rational or not, partial vectors,
// points past the grid's limit, with and without the per-pixel test), and
// the live fill must agree with evaluating the surface and rounding it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "geometry/spline_rows.h"
#include "geometry/surface_grid.h"
#include "sampling/kernels_hwy.h"
#include "sampling/resampler.h"

namespace stfx {
namespace {

struct RunData {
  std::vector<double> basis, cx, cy, cz, cw;
  std::vector<std::int32_t> x, y, t;
  spline_rows::Run run;
};

// A run of `width` pixels of degree `degree`; `far` puts some curve points
// past the grid's limit.
RunData make_run(int width, int degree, bool rational, bool far, std::mt19937& random) {
  RunData data;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> coordinate(-40.0, 1300.0);
  data.basis.resize(static_cast<std::size_t>(degree + 1) * width);
  for (int i = 0; i < width; ++i) {
    double sum = 0.0;
    for (int k = 0; k <= degree; ++k) sum += data.basis[static_cast<std::size_t>(k) * width + i] = unit(random);
    for (int k = 0; k <= degree; ++k) data.basis[static_cast<std::size_t>(k) * width + i] /= sum;
  }
  for (int k = 0; k <= degree; ++k) {
    const double w = rational ? 0.5 + unit(random) : 1.0;
    data.cw.push_back(w);
    data.cx.push_back(w * (far && k == 1 ? 80000.0 : coordinate(random)));
    data.cy.push_back(w * coordinate(random));
    data.cz.push_back(w * coordinate(random) / 5.0);
  }
  data.x.assign(static_cast<std::size_t>(width), 7);
  data.y.assign(static_cast<std::size_t>(width), 7);
  data.t.assign(static_cast<std::size_t>(width), 7);
  spline_rows::Run& r = data.run;
  r.basis = data.basis.data();
  r.width = width;
  r.cx = data.cx.data(), r.cy = data.cy.data(), r.cz = data.cz.data(), r.cw = data.cw.data();
  r.set_map({0.5, 0.5, 1.0}, {-0.25, -0.25, 3.0});
  r.degree = degree;
  r.rational = rational;
  r.inside = !far;
  r.from = 0;
  r.to = width;
  r.x = data.x.data(), r.y = data.y.data(), r.t = data.t.data();
  return data;
}

TEST(SplineRows, EveryPortableTargetFillsTheScalarCodesGrid) {
  const std::vector<std::string> targets = portable_kernel_targets();
  ASSERT_FALSE(targets.empty());
  std::mt19937 random(17);
  int compared = 0;
  int background = 0;
  for (const int width : {1, 5, 37, 64}) {
    for (int degree = 1; degree <= 5; ++degree) {
      for (const bool rational : {false, true}) {
        for (const bool far : {false, true}) {
          RunData data = make_run(width, degree, rational, far, random);
          spline_rows::fill_run_scalar(data.run);
          const auto x = data.x, y = data.y, t = data.t;
          for (const std::int32_t v : x) background += v == kNoPoint ? 1 : 0;
          for (const std::string& target : targets) {
            use_portable_kernel_target(target);
            std::fill(data.x.begin(), data.x.end(), 7);
            spline_rows::fill_run(data.run);
            const std::string what = target + " (" + spline_rows::fill_run_target() + "), width " +
                                     std::to_string(width) + ", degree " + std::to_string(degree) +
                                     (rational ? ", rational" : "") + (far ? ", far" : "");
            EXPECT_EQ(data.x, x) << what;
            EXPECT_EQ(data.y, y) << what;
            EXPECT_EQ(data.t, t) << what;
            ++compared;
          }
          use_portable_kernel_target("");
          // A run known to be inside gives the same grid without the test.
          if (!far) {
            data.run.inside = false;
            spline_rows::fill_run(data.run);
            EXPECT_EQ(data.x, x) << "checked, degree " << degree;
          }
        }
      }
    }
  }
  EXPECT_GT(compared, 80);
  EXPECT_GT(background, 10) << "the far runs must reach past the limit";
}

// A rational bicubic NURBS through a 4:2:0 chroma map: the live fill (the
// spline rows) against evaluate() at each pixel centre, mapped and rounded.
TEST(SplineRows, TheLiveFillAgreesWithEvaluatingTheSurface) {
  Surface s;
  s.kind = SurfaceKind::Nurbs;
  SplineSurface& sp = s.spline;
  sp.columns = 6;
  sp.rows = 5;
  for (int b = 0; b < sp.rows; ++b) {
    for (int a = 0; a < sp.columns; ++a) {
      sp.points.emplace_back(-0.5 + 64.0 * a, -0.5 + 45.0 * b, 20.0 + 9.0 * std::sin(1.3 * a + 0.7 * b));
      sp.weights.push_back(0.6 + 0.3 * std::cos(0.9 * a * b));
    }
  }
  sp.knots_u = clamped_uniform_knots(sp.columns, 3);
  sp.knots_v = clamped_uniform_knots(sp.rows, 3);
  const VolumeExtent extent{320, 180, 40};
  auto path = SurfacePath::create({s}, Between::Explicit, 0, extent);
  ASSERT_TRUE(path) << path.error().message;
  SurfaceGrid grid;
  grid.allocate(160, 90);
  SurfacePath::FillOptions options;
  options.map = PointMap::component(2, 2);
  options.du = 2.0 / 320;
  options.dv = 2.0 / 180;
  options.threads = 2;
  ASSERT_TRUE(path->fill(0, options, grid));
  int exact = 0;
  for (int j = 0; j < grid.height; ++j) {
    for (int i = 0; i < grid.width; ++i) {
      const auto p = evaluate(s, extent, (i + 0.5) * options.du, (j + 0.5) * options.dv);
      ASSERT_TRUE(p);
      const glm::dvec3 q = options.map(*p);
      const std::size_t at = grid.index(i, j);
      const std::int32_t expected[3] = {static_cast<std::int32_t>(std::floor(q.x * kGridOne + 0.5)),
                                        static_cast<std::int32_t>(std::floor(q.y * kGridOne + 0.5)),
                                        static_cast<std::int32_t>(std::floor(q.z * kGridOne + 0.5))};
      const std::int32_t got[3] = {grid.x[at], grid.y[at], grid.t[at]};
      bool same = true;
      for (int a = 0; a < 3; ++a) {
        EXPECT_LE(std::abs(got[a] - expected[a]), 1) << "pixel " << i << ", " << j << ", axis " << a;
        same = same && got[a] == expected[a];
      }
      exact += same ? 1 : 0;
    }
  }
  EXPECT_GE(exact, grid.width * grid.height * 99 / 100) << "a unit apart only where a rounding falls on a half";
}

// The classes the surface resampler runs on: the kernels' box (2), the
// volume's (1), neither (0); bounds included, kNoPoint outside.
TEST(ClassifyPoints, EveryPortableTargetClassifiesAlike) {
  kernels::PointBoxes boxes{};
  for (int a = 0; a < 3; ++a) {
    boxes.volume_lo[a] = -32768;
    boxes.volume_hi[a] = (20 + 10 * a) * 65536;
    boxes.kernel_lo[a] = 0;
    boxes.kernel_hi[a] = (19 + 10 * a) * 65536;
  }
  std::mt19937 random(5);
  std::vector<std::int32_t> x, y, t;
  const auto near_bound = [&](int a) {
    const std::int32_t bounds[4] = {boxes.volume_lo[a], boxes.volume_hi[a], boxes.kernel_lo[a], boxes.kernel_hi[a]};
    return bounds[random() % 4] + static_cast<std::int32_t>(random() % 3) - 1;
  };
  for (int k = 0; k < 301; ++k) {
    x.push_back(k % 50 == 0 ? kNoPoint : near_bound(0));
    y.push_back(k % 7 == 0 ? 10 * 65536 : near_bound(1));
    t.push_back(k % 5 == 0 ? 10 * 65536 : near_bound(2));
  }
  std::vector<std::uint8_t> expected;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const auto in = [&](const std::int32_t* lo, const std::int32_t* hi) {
      return x[k] >= lo[0] && x[k] <= hi[0] && y[k] >= lo[1] && y[k] <= hi[1] && t[k] >= lo[2] && t[k] <= hi[2];
    };
    expected.push_back(static_cast<std::uint8_t>((in(boxes.kernel_lo, boxes.kernel_hi) ? 1 : 0) +
                                                 (in(boxes.volume_lo, boxes.volume_hi) ? 1 : 0)));
  }
  int counts[3] = {0, 0, 0};
  for (const std::uint8_t c : expected) ++counts[c];
  EXPECT_GT(counts[0], 10);
  EXPECT_GT(counts[1], 10);
  EXPECT_GT(counts[2], 10);
  for (const std::string& target : portable_kernel_targets()) {
    use_portable_kernel_target(target);
    for (const int n : {301, 17, 3}) {
      std::vector<std::uint8_t> classes(static_cast<std::size_t>(n), 9);
      kernels::classify_points({x.data(), y.data(), t.data(), n}, boxes, classes.data());
      EXPECT_EQ(classes, std::vector<std::uint8_t>(expected.begin(), expected.begin() + n)) << target << ", " << n;
    }
  }
  use_portable_kernel_target("");
}

}  // namespace
}  // namespace stfx
