// The thesis's modes: parallel, interpolate (linear and slerp), constrain-t,
// piecewise paths, slow/fast motion and reversal by the slice count.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "geometry/slicing.h"

namespace stfx {
namespace {

const Plane kFront = plane_from_axes({-0.5, -0.5, 0}, {1, 0, 0}, {0, 1, 0});
const Plane kBack = plane_from_axes({-0.5, -0.5, 100}, {1, 0, 0}, {0, 1, 0});

void expect_near(const glm::dvec3& a, const glm::dvec3& b, double tol = 1e-9) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(Slicing, ExplicitGivesThePlanesAsTheyAre) {
  auto planes = make_slices({kFront, kBack}, {SliceMode::Explicit});
  ASSERT_TRUE(planes);
  ASSERT_EQ(planes->size(), 2u);
  EXPECT_EQ((*planes)[1], kBack);
}

TEST(Slicing, ParallelWithOnePlaneStepsOneVoxelAlongTheNormal) {
  Plane tilted = plane_from_axes({0, 0, 0}, {1, 0, 1}, {0, 1, 0});
  auto planes = make_slices({tilted}, {SliceMode::Parallel, 5});
  ASSERT_TRUE(planes);
  ASSERT_EQ(planes->size(), 5u);
  const glm::dvec3 n = glm::normalize(glm::cross(tilted.u, tilted.v));
  for (int k = 0; k < 5; ++k) {
    expect_near((*planes)[static_cast<std::size_t>(k)].origin, static_cast<double>(k) * n);
    EXPECT_EQ((*planes)[static_cast<std::size_t>(k)].u, tilted.u);
  }
  // Constrained: steps along t instead.
  SliceOptions constrained{SliceMode::Parallel, 5};
  constrained.constrain_t = true;
  auto along_t = make_slices({tilted}, constrained);
  expect_near((*along_t)[3].origin, {0, 0, 3});
}

TEST(Slicing, ParallelWithFrontAndBackSpacesOriginsEvenly) {
  Plane back = kBack;
  back.u = {0, 0, 1};  // back's axes are ignored in parallel mode
  auto planes = make_slices({kFront, back}, {SliceMode::Parallel, 11});
  ASSERT_TRUE(planes);
  for (int k = 0; k <= 10; ++k) {
    expect_near((*planes)[static_cast<std::size_t>(k)].origin, {-0.5, -0.5, 10.0 * k});
    EXPECT_EQ((*planes)[static_cast<std::size_t>(k)].u, kFront.u);
  }
}

TEST(Slicing, InterpolateRunsFrontToBackAndSlicesSetTheSpeed) {
  auto normal = make_slices({kFront, kBack}, {SliceMode::Interpolate, 101});
  ASSERT_TRUE(normal);
  expect_near((*normal)[37].origin, {-0.5, -0.5, 37});
  auto slow = make_slices({kFront, kBack}, {SliceMode::Interpolate, 401});
  EXPECT_EQ(slow->size(), 401u);
  expect_near((*slow)[1].origin - (*slow)[0].origin, {0, 0, 0.25});
  auto fast = make_slices({kFront, kBack}, {SliceMode::Interpolate, 26});
  expect_near((*fast)[1].origin - (*fast)[0].origin, {0, 0, 4});
  auto reversed = make_slices({kBack, kFront}, {SliceMode::Interpolate, 101});
  expect_near((*reversed)[0].origin, {-0.5, -0.5, 100});
  expect_near((*reversed)[100].origin, {-0.5, -0.5, 0});
  // Without --slices: one slice per frame of the distance (normal speed).
  auto defaulted = make_slices({kFront, kBack}, {SliceMode::Interpolate});
  EXPECT_EQ(defaulted->size(), 101u);
}

TEST(Slicing, InterpolateBlendsAxesLinearlyLikeTheThesis) {
  Plane back = plane_from_axes({10, 0, 50}, {0, 0, 1}, {0, 1, 0});
  auto planes = make_slices({kFront, back}, {SliceMode::Interpolate, 3});
  ASSERT_TRUE(planes);
  expect_near((*planes)[1].u, {0.5, 0, 0.5});
  expect_near((*planes)[1].origin, {4.75, -0.25, 25});
}

TEST(Slicing, SlerpKeepsThePlaneRigid) {
  // Front: frame-parallel. Back: the x axis turned 90 degrees into time (a cross-section).
  Plane back = plane_from_axes({0, 0, 0}, {0, 0, 2}, {0, 2, 0});
  SliceOptions options{SliceMode::Interpolate, 9};
  options.axes = AxesInterpolation::Slerp;
  Plane front = plane_from_axes({0, 0, 0}, {2, 0, 0}, {0, 2, 0});
  auto planes = make_slices({front, back}, options);
  ASSERT_TRUE(planes);
  for (const Plane& p : *planes) {
    EXPECT_NEAR(glm::length(p.u), 2.0, 1e-9);  // linear blending would shrink it to 1.41 halfway
    EXPECT_NEAR(glm::length(p.v), 2.0, 1e-9);
    EXPECT_NEAR(glm::dot(p.u, p.v), 0.0, 1e-9);
  }
  expect_near((*planes)[4].u, {std::sqrt(2.0), 0, std::sqrt(2.0)});
  expect_near(planes->back().u, back.u);
}

TEST(Slicing, MoreThanTwoPlanesArePiecewise) {
  Plane mid = plane_from_axes({-0.5, -0.5, 10}, {1, 0, 0}, {0, 1, 0});
  auto planes = make_slices({kFront, mid, kBack}, {SliceMode::Interpolate, 5});
  ASSERT_TRUE(planes);
  expect_near((*planes)[1].origin, {-0.5, -0.5, 5});
  expect_near((*planes)[2].origin, {-0.5, -0.5, 10});
  expect_near((*planes)[3].origin, {-0.5, -0.5, 55});
}

TEST(Slicing, ConstrainTKeepsTheFrontsFootprint) {
  Plane back = plane_from_axes({30, 20, 60}, {1, 0, 0.5}, {0, 1, 0});
  SliceOptions options{SliceMode::Interpolate, 4};
  options.constrain_t = true;
  auto planes = make_slices({kFront, back}, options);
  for (const Plane& p : *planes) {
    EXPECT_EQ(p.origin.x, -0.5);
    EXPECT_EQ(p.origin.y, -0.5);
  }
  EXPECT_DOUBLE_EQ(planes->back().origin.z, 60);
}

TEST(Slicing, RefusesWhatCannotWork) {
  EXPECT_FALSE(make_slices({}, {SliceMode::Explicit}));
  EXPECT_FALSE(make_slices({kFront}, {SliceMode::Interpolate, 10}));
  EXPECT_FALSE(make_slices({kFront}, {SliceMode::Parallel}));
  EXPECT_FALSE(make_slices({kFront, kBack}, {SliceMode::Explicit, 7}));
}

}  // namespace
}  // namespace stfx
