// Surfaces: evaluation of each kind, the frames between keys, planes in
// disguise giving the plane's bytes, and the physics of curved cuts through
// a moving square (tests/synthetic.h).
#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "geometry/expression.h"
#include "geometry/surface_grid.h"
#include "sampling/surface_resampler.h"
#include "synthetic.h"

namespace stfx {
namespace {

constexpr VolumeExtent kExtent{160, 120, 40};

Surface bezier_of_plane(const Plane& plane, const VolumeExtent& e, int order) {
  // Evenly spaced control points of a Bezier patch parametrise it linearly.
  Surface s;
  s.kind = SurfaceKind::Bezier;
  s.spline.columns = order;
  s.spline.rows = order;
  s.spline.degree_u = order - 1;
  s.spline.degree_v = order - 1;
  for (int b = 0; b < order; ++b) {
    for (int a = 0; a < order; ++a) {
      const double u = static_cast<double>(a) / (order - 1);
      const double v = static_cast<double>(b) / (order - 1);
      s.spline.points.push_back(plane.origin + u * e.width * plane.u + v * e.height * plane.v);
    }
  }
  s.spline.knots_u = clamped_uniform_knots(order, order - 1);
  s.spline.knots_v = clamped_uniform_knots(order, order - 1);
  return s;
}

Surface heightfield(const std::string& expression, double t_black, double t_white) {
  Surface s;
  s.kind = SurfaceKind::Heightfield;
  ExpressionError error;
  auto field = compile_expression(expression, error);
  EXPECT_TRUE(field) << error.problem;
  s.heightfield.function = *field;
  s.heightfield.expression = expression;
  s.heightfield.t_black = t_black;
  s.heightfield.t_white = t_white;
  return s;
}

Surface quadric(std::array<double, 10> a, QuadricRoot root = QuadricRoot::Low) {
  Surface s;
  s.kind = SurfaceKind::Quadric;
  s.quadric.coefficients = a;
  s.quadric.root = root;
  return s;
}

// Frame k of a path rendered through the points (or the plane found).
Image render(SurfacePath& path, int k, const Volume& volume, Interpolation interp, bool detect_plane,
             std::optional<Plane>* plane_found = nullptr) {
  SurfaceGrid grid;
  grid.allocate(volume.layout().width, volume.layout().height);
  SurfacePath::FillOptions options;
  options.detect_plane = detect_plane;
  auto plane = path.fill(k, options, grid);
  EXPECT_TRUE(plane) << plane.error().message;
  Image out;
  out.allocate({grid.width, grid.height, volume.layout().channels});
  SampleSettings settings;
  settings.interpolation = interp;
  if (plane && *plane) {
    resample(volume.view(), **plane, out, settings);
  } else {
    EXPECT_TRUE(resample_points(volume.view(), grid, out, settings));
  }
  if (plane_found != nullptr) *plane_found = plane ? *plane : std::nullopt;
  return out;
}

Image render_plane(const Plane& plane, const Volume& volume, Interpolation interp) {
  Image out;
  out.allocate(volume.layout());
  SampleSettings settings;
  settings.interpolation = interp;
  resample(volume.view(), plane, out, settings);
  return out;
}

SurfacePath path_of(std::vector<Surface> keys, Between between, int slices = 0, const VolumeExtent& extent = kExtent) {
  auto made = SurfacePath::create(std::move(keys), between, slices, extent);
  EXPECT_TRUE(made) << made.error().message;
  return std::move(*made);
}

TEST(Surfaces, ClampedUniformKnots) {
  EXPECT_EQ(clamped_uniform_knots(4, 3), (std::vector<double>{0, 0, 0, 0, 1, 1, 1, 1}));
  EXPECT_EQ(clamped_uniform_knots(4, 2), (std::vector<double>{0, 0, 0, 0.5, 1, 1, 1}));
  EXPECT_EQ(clamped_uniform_knots(2, 1), (std::vector<double>{0, 0, 1, 1}));
}

TEST(Surfaces, ARationalQuadraticIsACircle) {
  // A quarter circle of radius 100 around (200, 60) in x-t, weights 1, 1/sqrt 2, 1,
  // extruded along y: every point lies on the circle.
  Surface s;
  s.kind = SurfaceKind::Nurbs;
  s.spline.columns = 3;
  s.spline.rows = 2;
  s.spline.degree_u = 2;
  s.spline.degree_v = 1;
  const double w = std::sqrt(0.5);
  for (double y : {0.0, 119.0}) {
    s.spline.points.insert(s.spline.points.end(), {{300, y, 60}, {300, y, 160}, {200, y, 160}});
    s.spline.weights.insert(s.spline.weights.end(), {1.0, w, 1.0});
  }
  s.spline.knots_u = clamped_uniform_knots(3, 2);
  s.spline.knots_v = clamped_uniform_knots(2, 1);
  for (double u = 0; u <= 1.0; u += 0.125) {
    const auto p = evaluate(s, kExtent, u, 0.3);
    ASSERT_TRUE(p);
    EXPECT_NEAR(std::hypot(p->x - 200, p->z - 60), 100.0, 1e-9) << u;
    EXPECT_NEAR(p->y, 0.3 * 119.0, 1e-9);
  }
}

TEST(Surfaces, QuadricRootsAndWhereThereAreNone) {
  // t^2 - x + 100 = 0: t = +-sqrt(x - 100), none for x < 100.
  const Surface s = quadric({0, 0, 1, 0, 0, 0, -1, 0, 0, 100});
  EXPECT_DOUBLE_EQ(*quadric_t(s.quadric, kExtent, 116, 3), -4.0);
  Surface high = s;
  high.quadric.root = QuadricRoot::High;
  EXPECT_DOUBLE_EQ(*quadric_t(high.quadric, kExtent, 116, 3), 4.0);
  EXPECT_FALSE(quadric_t(s.quadric, kExtent, 99.5, 3));
  // Linear in t (a2 = 0): t = x / 8.
  EXPECT_DOUBLE_EQ(*quadric_t(quadric({0, 0, 0, 0, 0, 0, 1, 0, -8, 0}).quadric, kExtent, 40, 0), 5.0);

  // Rendered: x < 100 is background; elsewhere the frame nearest sqrt(x - 100).
  const Volume volume = test::coordinate_volume(160, 120, 40);
  SurfacePath path = path_of({high}, Between::Explicit);
  const Image out = render(path, 0, volume, Interpolation::Nearest, true);
  for (int i = 0; i < 160; ++i) {
    const int j = 7;
    const std::uint8_t got = out.row(j)[i];
    if (i < 100) {
      EXPECT_EQ(got, 0) << i;
      continue;
    }
    const int t = static_cast<int>(std::floor(std::sqrt(i - 100.0) + 0.5));
    EXPECT_EQ(got, (i + 3 * j + 7 * t) % 256) << i;
  }
}

TEST(Surfaces, TheThesisQuadricOfCodeSample1) {
  // vtkQuadric .5 1 .2 0 .1 0 0 .2 0 0, on vtkSampleFunction's [-1, 1]^3
  // lattice: at the frame's centre F = 0.2 t^2 = value.
  Surface s = quadric({0.5, 1, 0.2, 0, 0.1, 0, 0, 0.2, 0, 0}, QuadricRoot::High);
  s.quadric.space = QuadricSpace::Unit;
  s.quadric.value = 0.2;
  const VolumeExtent e{161, 121, 41};  // odd sizes: voxel 80, 60 is the centre
  const auto t = quadric_t(s.quadric, e, 80, 60);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, (1.0 + 1.0) * 40 / 2.0, 1e-12);  // t' = 1: the last frame
  s.quadric.root = QuadricRoot::Low;
  EXPECT_NEAR(*quadric_t(s.quadric, e, 80, 60), 0.0, 1e-12);  // t' = -1: the first
  // A corner (x' = y' = -1): 0.5 + 1 - 0.2 + 0.2 t^2 - 0.1 t = 0.2 has no real root.
  EXPECT_FALSE(quadric_t(s.quadric, e, 0, 0));
}

TEST(Surfaces, PlanesWrittenAsBezierOrHeightfieldGiveThePlanesBytes) {
  const Volume volume = test::coordinate_volume(160, 120, 40, 3);
  const Plane oblique = plane_from_axes({-3.25, 1.5, 2.0}, {0.98, 0.03, 0.11}, {-0.02, 1.01, 0.07});
  const Plane flat = plane_from_axes({-0.5, -0.5, 17.25}, {1, 0, 0}, {0, 1, 0});
  for (const Interpolation interp : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
    for (int order : {2, 4}) {
      SurfacePath path = path_of({bezier_of_plane(oblique, kExtent, order)}, Between::Explicit);
      std::optional<Plane> found;
      const Image out = render(path, 0, volume, interp, true, &found);
      ASSERT_TRUE(found) << "a bezier net of a plane is a plane";
      EXPECT_EQ(out.pixels, render_plane(oblique, volume, interp).pixels) << order;
    }
    // A heightfield whose map is constant: the frame plane t = 17.25.
    SurfacePath path = path_of({heightfield("0.25", 17, 18)}, Between::Explicit);
    std::optional<Plane> found;
    const Image out = render(path, 0, volume, interp, true, &found);
    ASSERT_TRUE(found);
    EXPECT_EQ(found->origin, flat.origin);
    EXPECT_EQ(found->u, flat.u);
    EXPECT_EQ(found->v, flat.v);
    EXPECT_EQ(out.pixels, render_plane(flat, volume, interp).pixels);
  }
}

TEST(Surfaces, ThePointsPathAgreesWithThePlanePathOnPlanes) {
  // Without plane detection the same plane goes through the grid's 16.16
  // points: nearest identical, linear and cubic within 1.
  const Volume volume = test::coordinate_volume(160, 120, 40, 3);
  const Plane oblique = plane_from_axes({-3.25, 1.5, 2.0}, {0.98, 0.03, 0.11}, {-0.02, 1.01, 0.07});
  for (const Interpolation interp : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
    SurfacePath path = path_of({surface_of_plane(oblique)}, Between::Explicit);
    const Image points = render(path, 0, volume, interp, false);
    const Image plane = render_plane(oblique, volume, interp);
    int worst = 0;
    for (std::size_t n = 0; n < plane.pixels.size(); ++n) {
      worst = std::max(worst, std::abs(points.pixels[n] - plane.pixels[n]));
    }
    EXPECT_LE(worst, interp == Interpolation::Nearest ? 0 : 1) << static_cast<int>(interp);
  }
}

// A bumpy bicubic net over the extent, t within the volume.
Surface bumpy_nurbs() {
  Surface s;
  s.kind = SurfaceKind::Nurbs;
  s.spline.columns = 6;
  s.spline.rows = 5;
  s.spline.degree_u = 3;
  s.spline.degree_v = 3;
  for (int b = 0; b < 5; ++b) {
    for (int a = 0; a < 6; ++a) {
      s.spline.points.emplace_back(-5 + 34.0 * a, -3 + 32.0 * b, 19 + 17 * std::sin(2.1 * a + 1.3 * b));
      s.spline.weights.push_back(1.0 + 0.5 * ((a + b) % 3));
    }
  }
  s.spline.knots_u = clamped_uniform_knots(6, 3);
  s.spline.knots_v = clamped_uniform_knots(5, 3);
  return s;
}

TEST(Surfaces, EveryPortableTargetSamplesPointsAlike) {
  // Each target's points kernels against the scalar target's, and the best
  // kernels (hand-written where they run) against them, for 1 to 4
  // channels, in every voxel order (strips: taps straddling two strips).
  SurfacePath path = path_of({bumpy_nurbs()}, Between::Explicit);
  SurfaceGrid grid;
  grid.allocate(160, 120);
  ASSERT_TRUE(path.fill(0, {}, grid));
  const std::vector<std::string> targets = portable_kernel_targets();
  ASSERT_FALSE(targets.empty());
  for (int channels = 1; channels <= 4; ++channels) {
    for (const VoxelOrder order : {VoxelOrder::Rows, VoxelOrder::Strips, VoxelOrder::NarrowStrips}) {
      MemoryBudget budget(std::uint64_t{1} << 30);
      Volume volume = std::move(Volume::create({160, 120, channels}, 40, budget, "test", order).value());
      const Volume source = test::coordinate_volume(160, 120, 40, channels);
      for (std::size_t t = 0; t < 40; ++t) volume.push(source.frame_at(t));
      for (const Interpolation interp : {Interpolation::Nearest, Interpolation::Linear}) {
        SampleSettings settings;
        settings.interpolation = interp;
        std::vector<std::uint8_t> reference;
        // The portable kernels alone first (on x86 the hand-written AVX-512
        // linear kernel takes 3 and 4 channels where it runs: it must agree).
        limit_kernels(KernelLimit::Portable);
        for (auto it = targets.rbegin(); it != targets.rend(); ++it) {  // the scalar one first
          use_portable_kernel_target(*it);
          Image out;
          out.allocate({160, 120, channels});
          ASSERT_TRUE(resample_points(volume.view(), grid, out, settings));
          if (reference.empty()) {
            reference = out.pixels;
          } else {
            EXPECT_EQ(out.pixels, reference) << *it << ", " << channels << " channels, order "
                                             << static_cast<int>(order) << ", interp " << static_cast<int>(interp);
          }
        }
        use_portable_kernel_target("");
        limit_kernels(KernelLimit::Best);
        Image best;
        best.allocate({160, 120, channels});
        ASSERT_TRUE(resample_points(volume.view(), grid, best, settings));
        EXPECT_EQ(best.pixels, reference)
            << "the best kernels, " << channels << " channels, order " << static_cast<int>(order);
      }
    }
  }
}

TEST(Surfaces, WarpStartsAtTheFrontAndEndsAtTheBack) {
  const Volume volume = test::coordinate_volume(160, 120, 40, 3);
  const Plane front = plane_from_axes({-0.5, -0.5, 3.0}, {1, 0, 0.05}, {0, 1, 0});
  Surface back;
  back.kind = SurfaceKind::Bezier;
  back.spline.columns = 3;
  back.spline.rows = 2;
  back.spline.degree_u = 2;
  back.spline.degree_v = 1;
  back.spline.points = {{-0.5, -0.5, 30},  {80, -0.5, 5},  {159.5, -0.5, 36},
                        {-0.5, 119.5, 20}, {80, 119.5, 2}, {159.5, 119.5, 30}};
  back.spline.knots_u = clamped_uniform_knots(3, 2);
  back.spline.knots_v = clamped_uniform_knots(2, 1);
  SurfacePath path = path_of({surface_of_plane(front), back}, Between::Warp, 7);
  ASSERT_EQ(path.slices(), 7);
  SurfacePath back_alone = path_of({back}, Between::Explicit);
  for (const Interpolation interp : {Interpolation::Nearest, Interpolation::Linear}) {
    EXPECT_EQ(render(path, 0, volume, interp, true).pixels, render_plane(front, volume, interp).pixels);
    EXPECT_EQ(render(path, 6, volume, interp, true).pixels, render(back_alone, 0, volume, interp, true).pixels);
  }
  // Halfway: the mean of the two surfaces' points.
  for (const auto& [u, v] : {std::pair{0.1, 0.2}, {0.5, 0.5}, {0.93, 0.71}}) {
    const glm::dvec3 a = *evaluate(surface_of_plane(front), kExtent, u, v);
    const glm::dvec3 b = *evaluate(back, kExtent, u, v);
    const glm::dvec3 mid = *path.point(3, u, v);
    EXPECT_NEAR(glm::length(mid - 0.5 * (a + b)), 0.0, 1e-9);
  }
}

TEST(Surfaces, ParallelMovesTheFrontAlongTToTheBacksMeanT) {
  SurfacePath path = path_of({heightfield("u", 4, 10), heightfield("0", 30, 30)}, Between::Parallel, 5);
  // Front mean t = 7 (u averages 0.5), back 30: frame k is the front + k/4 * 23.
  for (int k = 0; k < 5; ++k) {
    const glm::dvec3 p = *path.point(k, 0.25, 0.5);
    EXPECT_NEAR(p.z, 4 + 6 * 0.25 + 23.0 * k / 4, 1e-9);
  }
  // Default slices: one per frame of mean-t distance, plus one.
  EXPECT_EQ(path_of({heightfield("u", 4, 10), heightfield("0", 30, 30)}, Between::Parallel).slices(), 24);
}

// The moving square: 30 wide, rows 5..34, left edge at 10 + 2t (nearest
// sampling shows frame round(t)).
Volume square() {
  return test::moving_square(160, 120, 40, 10.0, 2.0, 30, 5);
}

// The first bright pixel of row j, or -1.
int left_edge(const Image& out, int j) {
  for (int i = 0; i < out.layout.width; ++i) {
    if (out.row(j)[i] > 127) return i;
  }
  return -1;
}
int bright_run(const Image& out, int j) {
  int n = 0;
  for (int i = 0; i < out.layout.width; ++i) n += out.row(j)[i] > 127 ? 1 : 0;
  return n;
}

TEST(SurfacePhysics, AHeightfieldRampInYShearsTheEdgeAtTwiceItsSlope) {
  // t = 5 + 30 v: 0.25 frame a row, so the edge leans 0.5 pixel a row.
  const Volume volume = square();
  SurfacePath path = path_of({heightfield("v", 5, 35)}, Between::Explicit);
  const Image out = render(path, 0, volume, Interpolation::Nearest, true);
  for (int j = 5; j < 35; ++j) {
    const double t = 5 + 30 * (j + 0.5) / 120;
    EXPECT_EQ(left_edge(out, j), 10 + 2 * static_cast<int>(std::floor(t + 0.5))) << j;
  }
  // The lean, fitted over the rows (nearest steps it 2 pixels at a time).
  double sy = 0, sx = 0, syy = 0, sxy = 0;
  const int n = 30;
  for (int j = 5; j < 35; ++j) {
    const double x = left_edge(out, j);
    sy += j;
    sx += x;
    syy += static_cast<double>(j) * j;
    sxy += j * x;
  }
  EXPECT_NEAR((n * sxy - sy * sx) / (n * syy - sy * sy), 0.5, 0.03);
}

TEST(SurfacePhysics, AHeightfieldRampInXStretchesTheSquareAsSlitScan) {
  // t = 2 + b x with b = 0.25 frame a pixel (t_white - t_black = 40): a
  // pixel x shows the square where 10 + 2 t(x) <= x < 40 + 2 t(x), so the
  // square spans x = (10 + 4) / (1 - 2b) .. (40 + 4) / (1 - 2b): 28 .. 88,
  // 60 wide instead of 30 (nearest: t rounded per pixel).
  const Volume volume = square();
  SurfacePath path = path_of({heightfield("u", 2.0 - 0.125, 42.0 - 0.125)}, Between::Explicit);
  const Image out = render(path, 0, volume, Interpolation::Nearest, true);
  for (int j : {5, 20, 34}) {
    for (int i = 0; i < 160; ++i) {
      const int left = 10 + 2 * static_cast<int>(std::floor(2 + 0.25 * i + 0.5));
      EXPECT_EQ(out.row(j)[i] > 127, i >= left && i < left + 30) << i << ", " << j;
    }
    EXPECT_EQ(left_edge(out, j), 28) << j;
    EXPECT_NEAR(bright_run(out, j), 60, 2) << j;
  }
}

TEST(SurfacePhysics, AParaboloidBendsThePathAsPredicted) {
  // t = 4 + 0.05 (y - 20)^2 as the quadric a1 y^2 + a7 y + a8 t + a9 = 0.
  const double k = 0.05;
  const Volume volume = square();
  SurfacePath path = path_of({quadric({0, k, 0, 0, 0, 0, 0, -40 * k, -1, 4 + 400 * k})}, Between::Explicit);
  const Image out = render(path, 0, volume, Interpolation::Nearest, true);
  for (int j = 5; j < 35; ++j) {
    const double t = 4 + k * (j - 20) * (j - 20);
    EXPECT_EQ(left_edge(out, j), 10 + 2 * static_cast<int>(std::floor(t + 0.5))) << j;
  }
  // The bend: the edge at the middle row is left of the edge at both ends.
  EXPECT_LT(left_edge(out, 20), left_edge(out, 6) - 15);
  EXPECT_LT(left_edge(out, 20), left_edge(out, 34) - 15);
}

TEST(Surfaces, AHugeOrOutsidePointIsBackgroundAndAGiantVolumeIsRefused) {
  const Volume volume = test::coordinate_volume(16, 8, 4);
  SurfaceGrid grid;
  grid.allocate(2, 1);
  grid.x = {kNoPoint, 100 << 16};
  grid.y = {0, 0};
  grid.t = {0, 0};
  Image out;
  out.allocate({2, 1, 1});
  SampleSettings settings;
  settings.background = {77, 0, 0, 0};
  ASSERT_TRUE(resample_points(volume.view(), grid, out, settings));
  EXPECT_EQ(out.pixels[0], 77);
  EXPECT_EQ(out.pixels[1], 77);
  VolumeView giant = volume.view();
  giant.depth = 40000;
  EXPECT_FALSE(resample_points(giant, grid, out, settings));
}

}  // namespace
}  // namespace stfx
