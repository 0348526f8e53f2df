// Surfaces on the GLES renderer against the software one: the same frames
// pushed into both (the ring wrapped), the same surface grids sampled:
// nearest identical, linear identical at the points the CPU's kernels take
// and within one level elsewhere, cubic within one, background identical.
// Skipped, with the reason, where no EGL/GLES 3 is available.
#include <gtest/gtest.h>

#include <cmath>

#include "gles/gles_renderer.h"
#include "sampling/surface_resampler.h"
#include "software/software_renderer.h"

namespace stfx {
namespace {

std::vector<std::uint8_t> pattern(const PlaneLayout& layout, int t) {
  std::vector<std::uint8_t> frame(layout.bytes());
  for (std::size_t k = 0; k < frame.size(); ++k) {
    const auto v = static_cast<unsigned>(k * 2654435761u) ^ static_cast<unsigned>(t * 40503);
    frame[k] = static_cast<std::uint8_t>((v >> 13) & 0xFFu);
  }
  return frame;
}

// A bent net reaching past every side of a W x H x D volume, with holes.
SurfaceGrid bent_grid(int w, int h, int d, int out_w, int out_h) {
  Surface s;
  s.kind = SurfaceKind::Nurbs;
  s.spline.columns = 5;
  s.spline.rows = 4;
  s.spline.degree_u = 3;
  s.spline.degree_v = 2;
  for (int b = 0; b < 4; ++b) {
    for (int a = 0; a < 5; ++a) {
      s.spline.points.emplace_back(-3 + (w + 5) * a / 4.0, -2 + (h + 4) * b / 3.0,
                                   d / 2.0 + (d / 2.0 + 2) * std::sin(1.7 * a + 2.3 * b));
    }
  }
  s.spline.knots_u = clamped_uniform_knots(5, 3);
  s.spline.knots_v = clamped_uniform_knots(4, 2);
  auto path = SurfacePath::create({s}, Between::Explicit, 0, {w, h, d});
  EXPECT_TRUE(path);
  SurfaceGrid grid;
  grid.allocate(out_w, out_h);
  EXPECT_TRUE(path->fill(0, {}, grid));
  for (std::size_t k = 0; k < grid.x.size(); k += 37) grid.x[k] = kNoPoint;
  return grid;
}

class GlesSurfaceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto gles = open_gles_renderer();
    if (!gles) GTEST_SKIP() << "no GLES renderer here: " << gles.error().message;
    gpu_ = std::move(gles.value());
    cpu_ = make_software_renderer();
  }
  std::unique_ptr<Renderer> cpu_;
  std::unique_ptr<Renderer> gpu_;
};

TEST_F(GlesSurfaceTest, MatchesSoftwareOnABentSurface) {
  for (const int channels : {3, 1}) {
    const PlaneLayout layout{64, 48, channels};
    const int capacity = 20;
    ASSERT_TRUE(cpu_->allocate(layout, capacity));
    ASSERT_TRUE(gpu_->allocate(layout, capacity));
    for (int t = 0; t < 27; ++t) {  // wraps the ring
      const auto frame = pattern(layout, t);
      ASSERT_TRUE(cpu_->push(frame.data()));
      ASSERT_TRUE(gpu_->push(frame.data()));
    }
    const SurfaceGrid grid = bent_grid(64, 48, capacity, 70, 50);
    for (const Interpolation interp : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
      SCOPED_TRACE(std::to_string(channels) + " channels, interp " + std::to_string(static_cast<int>(interp)));
      SampleSettings settings;
      settings.interpolation = interp;
      settings.background = {17, 34, 51, 68};
      Image want, got;
      want.allocate({grid.width, grid.height, channels});
      got.allocate({grid.width, grid.height, channels});
      ASSERT_TRUE(cpu_->resample_points(grid, settings, want));
      auto done = gpu_->resample_points(grid, settings, got);
      ASSERT_TRUE(done) << done.error().message;
      const PointInterior in = kernel_interior(interp, 64, 48, capacity);
      int worst = 0;
      std::size_t kernel_differing = 0, background = 0, background_wrong = 0;
      for (std::size_t p = 0; p < grid.x.size(); ++p) {
        const bool kernel = grid.x[p] != kNoPoint && grid.x[p] >= in.lo[0] && grid.x[p] <= in.hi[0] &&
                            grid.y[p] >= in.lo[1] && grid.y[p] <= in.hi[1] && grid.t[p] >= in.lo[2] &&
                            grid.t[p] <= in.hi[2];
        for (int c = 0; c < channels; ++c) {
          const std::size_t at = p * channels + c;
          const int diff = std::abs(int{want.pixels[at]} - int{got.pixels[at]});
          worst = std::max(worst, diff);
          kernel_differing += kernel && diff != 0 ? 1 : 0;
          if (grid.x[p] == kNoPoint) {
            ++background;
            background_wrong += got.pixels[at] != settings.background[c] ? 1 : 0;
          }
        }
      }
      EXPECT_GT(background, 0U);
      EXPECT_EQ(background_wrong, 0U);
      EXPECT_LE(worst, interp == Interpolation::Nearest ? 0 : 1);
      if (interp == Interpolation::Linear) {
        EXPECT_EQ(kernel_differing, 0U);
      }
    }
  }
}

}  // namespace
}  // namespace stfx
