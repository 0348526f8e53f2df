// The thesis effects by their physics, on a square moving at a known speed:
// standstill, reversal, slow and fast motion, cross-sections.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "geometry/slicing.h"
#include "sampling/resampler.h"
#include "synthetic.h"

namespace stfx {
namespace {

constexpr int kW = 96;
constexpr int kH = 24;
constexpr int kN = 97;
constexpr double kSpeed = 0.5;  // pixels per frame
constexpr int kSide = 8;

std::vector<double> centroids(const Volume& volume, const std::vector<Plane>& planes, int w = kW, int h = kH) {
  std::vector<double> xs;
  Image out;
  out.allocate({w, h, 1});
  SampleSettings settings;
  settings.interpolation = Interpolation::Linear;
  for (const Plane& p : planes) {
    resample(volume.view(), p, out, settings);
    xs.push_back(test::centroid_x(out.pixels.data(), w, h));
  }
  return xs;
}

std::vector<Plane> slices(const Plane& front, const Plane& back, int n) {
  return make_slices({front, back}, {SliceMode::Interpolate, n}).value();
}

const Plane kFirstFrame = plane_from_axes({-0.5, -0.5, 0}, {1, 0, 0}, {0, 1, 0});
const Plane kLastFrame = plane_from_axes({-0.5, -0.5, kN - 1}, {1, 0, 0}, {0, 1, 0});

TEST(Effects, OriginalSpeedIsRecovered) {
  const Volume square = test::moving_square(kW, kH, kN, 10, kSpeed, kSide, 8);
  const auto xs = centroids(square, slices(kFirstFrame, kLastFrame, kN));
  EXPECT_NEAR(test::slope(xs), kSpeed, 1e-3);
}

TEST(Effects, StandstillPlanePerpendicularToTheMotionFreezesTheSquare) {
  const Volume square = test::moving_square(kW, kH, kN, 10, kSpeed, kSide, 8);
  // The square's spatio-temporal object has the axis (speed, 0, 1). A plane
  // perpendicular to it (x step 1 px, going back speed frames per px) stepped
  // along its normal (= that axis) keeps cutting the object in the same place.
  const Plane perpendicular = plane_from_axes({-0.5, -0.5, 30}, {1, 0, -kSpeed}, {0, 1, 0});
  const auto planes = make_slices({perpendicular}, {SliceMode::Parallel, 40}).value();
  const auto xs = centroids(square, planes);
  // Only where the whole square is cut inside the volume.
  std::vector<double> valid;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const glm::dvec3 o = planes[k].origin;
    if (o.z > 25 && o.z < kN - 5) valid.push_back(xs[k]);
  }
  ASSERT_GT(valid.size(), 20u);
  const auto [lo, hi] = std::minmax_element(valid.begin(), valid.end());
  EXPECT_LE(*hi - *lo, 0.5) << "the square moved " << *hi - *lo << " px";
  // Meanwhile the input moves it far.
  EXPECT_GT(kSpeed * static_cast<double>(valid.size()), 10.0);
}

TEST(Effects, FrontBehindBackReversesTheMotion) {
  const Volume square = test::moving_square(kW, kH, kN, 10, kSpeed, kSide, 8);
  const auto xs = centroids(square, slices(kLastFrame, kFirstFrame, kN));
  EXPECT_NEAR(test::slope(xs), -kSpeed, 1e-3);
  EXPECT_GT(xs.front(), xs.back());
}

TEST(Effects, FourTimesTheSlicesIsSlowMotionByFour) {
  const Volume square = test::moving_square(kW, kH, kN, 10, kSpeed, kSide, 8);
  const auto planes = slices(kFirstFrame, kLastFrame, 4 * (kN - 1) + 1);
  EXPECT_EQ(planes.size(), 4u * (kN - 1) + 1);
  const auto xs = centroids(square, planes);
  EXPECT_NEAR(test::slope(xs), kSpeed / 4, kSpeed / 4 * 0.02);
  // Per-frame motion is a quarter everywhere, not just on average.
  for (std::size_t k = 1; k < xs.size(); ++k) EXPECT_NEAR(xs[k] - xs[k - 1], kSpeed / 4, 0.05) << k;
}

TEST(Effects, AQuarterOfTheSlicesIsFastMotionByFour) {
  const Volume square = test::moving_square(kW, kH, kN, 10, kSpeed, kSide, 8);
  const auto xs = centroids(square, slices(kFirstFrame, kLastFrame, (kN - 1) / 4 + 1));
  EXPECT_EQ(xs.size(), static_cast<std::size_t>((kN - 1) / 4 + 1));
  EXPECT_NEAR(test::slope(xs), 4 * kSpeed, 1e-3);
}

TEST(Effects, CrossSectionColumnKIsColumnXOfFrameK) {
  const Volume volume = test::coordinate_volume(64, 32, 50, 3);
  constexpr int kX = 17;
  // x-t cross-section (thesis 4.1, YZ plane): the output's x axis runs through time.
  const Plane yz = plane_from_axes({kX, -0.5, -0.5}, {0, 0, 1}, {0, 1, 0});
  Image out;
  out.allocate({50, 32, 3});
  SampleSettings settings;
  resample(volume.view(), yz, out, settings);
  for (int k = 0; k < 50; ++k) {
    for (int y = 0; y < 32; ++y) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(out.row(y)[k * 3 + c], volume.frame_at(static_cast<std::size_t>(k))[(y * 64 + kX) * 3 + c])
            << k << "," << y;
      }
    }
  }
  // y-t (XZ plane): row k is row Y of frame k.
  constexpr int kY = 9;
  const Plane xz = plane_from_axes({-0.5, kY, -0.5}, {1, 0, 0}, {0, 0, 1});
  Image rows;
  rows.allocate({64, 50, 3});
  resample(volume.view(), xz, rows, settings);
  for (int k = 0; k < 50; ++k) {
    ASSERT_EQ(0, std::memcmp(rows.row(k), volume.frame_at(static_cast<std::size_t>(k)) + kY * 64 * 3, 64 * 3)) << k;
  }
}

TEST(Effects, LeaningForwardShearsTheSquare) {
  // A plane whose y axis leans into time (thesis 4.5): lower rows come from
  // later frames, so a square moving right leans right at the bottom.
  const Volume square = test::moving_square(kW, 40, kN, 10, 1.0, 30, 5);
  const Plane lean = plane_from_axes({-0.5, -0.5, 20}, {1, 0, 0}, {0, 1, 0.5});
  Image out;
  out.allocate({kW, 40, 1});
  SampleSettings settings;
  resample(square.view(), lean, out, settings);
  const double top = test::centroid_x(out.row(8), kW, 1);
  const double bottom = test::centroid_x(out.row(30), kW, 1);
  // 22 rows apart = 11 frames apart = 11 px at 1 px/frame.
  EXPECT_NEAR(bottom - top, 11.0, 0.5);
}

}  // namespace
}  // namespace stfx
