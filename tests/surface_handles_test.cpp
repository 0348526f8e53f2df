// Editing surfaces in a view (view/surface_handles.h, view/surface_editor.h):
// a plane's corner drag keeps it a plane through the dragged corner with the
// opposite corner fixed; control points move alone; moving along t moves
// every kind's points by exactly dt; picking finds the handle under the
// pointer (the nearer one when two coincide); a drag keeps the handle under
// the pointer on every camera, orthographic and perspective; tilting back
// and forth is exact.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include <glm/geometric.hpp>

#include "geometry/surface.h"
#include "view/surface_editor.h"
#include "view/surface_handles.h"

namespace stfx {
namespace {

constexpr VolumeExtent kExtent{64, 48, 40};

Surface flat_plane(double t) {
  return surface_of_plane(plane_from_axes({-0.5, -0.5, t}, {1, 0, 0}, {0, 1, 0}));
}

Surface bezier_3x3(double t) {
  Surface s;
  s.kind = SurfaceKind::Bezier;
  s.spline.columns = 3;
  s.spline.rows = 3;
  s.spline.degree_u = 2;
  s.spline.degree_v = 2;
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) s.spline.points.emplace_back(-0.5 + 32.0 * i, -0.5 + 24.0 * j, t + i + j);
  }
  s.spline.knots_u = clamped_uniform_knots(3, 2);
  s.spline.knots_v = clamped_uniform_knots(3, 2);
  return s;
}

void expect_near(const glm::dvec3& a, const glm::dvec3& b, double tolerance, const std::string& what) {
  EXPECT_NEAR(a.x, b.x, tolerance) << what;
  EXPECT_NEAR(a.y, b.y, tolerance) << what;
  EXPECT_NEAR(a.z, b.z, tolerance) << what;
}

TEST(SurfaceHandles, APlanesHandlesAreItsCornersAtTheFrameSize) {
  const auto handles = surface_handles(flat_plane(7), kExtent);
  ASSERT_EQ(handles.size(), 4U);
  expect_near(handles[0], {-0.5, -0.5, 7}, 0, "origin");
  expect_near(handles[1], {63.5, -0.5, 7}, 0, "right");
  expect_near(handles[2], {-0.5, 47.5, 7}, 0, "down");
  expect_near(handles[3], {63.5, 47.5, 7}, 0, "opposite");
  EXPECT_EQ(surface_handles(bezier_3x3(0), kExtent).size(), 9U);
  Surface quadric;
  quadric.kind = SurfaceKind::Quadric;
  EXPECT_TRUE(surface_handles(quadric, kExtent).empty());
}

TEST(SurfaceHandles, DraggingACornerKeepsTheOppositeOneAndMovesTheOthersHalfAsFar) {
  for (int corner = 0; corner < 4; ++corner) {
    Surface s = flat_plane(10);
    const auto before = surface_handles(s, kExtent);
    const glm::dvec3 delta{3, -2, 8};
    move_handle(s, kExtent, corner, before[corner] + delta);
    const auto after = surface_handles(s, kExtent);
    for (int k = 0; k < 4; ++k) {
      const glm::dvec3 expected =
          k == corner ? before[k] + delta : (k == 3 - corner ? before[k] : before[k] + 0.5 * delta);
      expect_near(after[k], expected, 1e-9,
                  "corner " + std::to_string(k) + " after dragging " + std::to_string(corner));
    }
    // Still the surface it says: S(1, 1) is the opposite-of-origin corner.
    const auto far = evaluate(s, kExtent, 1.0, 1.0);
    ASSERT_TRUE(far);
    expect_near(*far, after[3], 1e-9, "S(1, 1)");
  }
}

TEST(SurfaceHandles, AControlPointMovesAlone) {
  Surface s = bezier_3x3(5);
  const auto before = s.spline.points;
  move_handle(s, kExtent, 4, {30, 20, 25});
  for (std::size_t k = 0; k < before.size(); ++k) {
    expect_near(s.spline.points[k], k == 4 ? glm::dvec3{30, 20, 25} : before[k], 0, "point " + std::to_string(k));
  }
  // A bezier passes through its corner points, and the pulled centre pulls
  // the middle of the surface later.
  const auto corner = evaluate(s, kExtent, 0.0, 0.0);
  ASSERT_TRUE(corner);
  expect_near(*corner, before[0], 1e-12, "S(0, 0)");
  const auto middle_before = evaluate(bezier_3x3(5), kExtent, 0.5, 0.5);
  const auto middle = evaluate(s, kExtent, 0.5, 0.5);
  EXPECT_GT(middle->z, middle_before->z + 1.0);
  move_handle(s, kExtent, 9, {0, 0, 0});  // out of range: nothing
  move_handle(s, kExtent, -1, {0, 0, 0});
  expect_near(s.spline.points[0], before[0], 0, "out of range");
}

class ProductField final : public ScalarField {
 public:
  [[nodiscard]] double at(double u, double v) const override { return 0.25 + 0.5 * u * v; }
};

// Every kind: S moved along t is S + (0, 0, dt) wherever S has a point.
TEST(SurfaceHandles, MovingAlongTShiftsEveryKindByExactlyDt) {
  std::vector<Surface> kinds{flat_plane(3), bezier_3x3(4)};
  Surface heightfield;
  heightfield.kind = SurfaceKind::Heightfield;
  heightfield.heightfield.function = std::make_shared<ProductField>();
  heightfield.heightfield.t_black = 2;
  heightfield.heightfield.t_white = 30;
  kinds.push_back(heightfield);
  Surface mesh;
  mesh.kind = SurfaceKind::Mesh;
  mesh.mesh.positions = {{-0.5, -0.5, 4}, {63.5, -0.5, 9}, {-0.5, 47.5, 12}};
  mesh.mesh.uvs = {{0, 0}, {1, 0}, {0, 1}};
  mesh.mesh.triangles = {{0, 1, 2}};
  kinds.push_back(mesh);
  for (const QuadricSpace space : {QuadricSpace::Voxel, QuadricSpace::Unit}) {
    // A tilted paraboloid: t and its mixed terms all present.
    Surface quadric;
    quadric.kind = SurfaceKind::Quadric;
    quadric.quadric.space = space;
    quadric.quadric.coefficients =
        space == QuadricSpace::Voxel ? std::array<double, 10>{0.004, 0.006, 0.01, 0.001, 0.002, 0.003, 0.1, 0.2, -1, 3}
                                     : std::array<double, 10>{0.4, 0.6, 1.0, 0.1, 0.2, 0.3, 0.1, 0.2, -1, -0.5};
    quadric.quadric.root = QuadricRoot::Low;
    kinds.push_back(quadric);
  }
  for (const Surface& original : kinds) {
    const std::string kind(name_of<SurfaceKind>(kSurfaceKinds, original.kind));
    Surface moved = original;
    move_along_t(moved, kExtent, 6.5);
    int compared = 0;
    for (const double u : {0.1, 0.3, 0.5, 0.8}) {
      for (const double v : {0.05, 0.4, 0.9}) {
        const auto a = evaluate(original, kExtent, u, v);
        const auto b = evaluate(moved, kExtent, u, v);
        ASSERT_EQ(a.has_value(), b.has_value()) << kind << " at " << u << ", " << v;
        if (!a) continue;
        expect_near(*b, *a + glm::dvec3(0, 0, 6.5), 1e-7, kind + " at " + std::to_string(u) + ", " + std::to_string(v));
        ++compared;
      }
    }
    EXPECT_GT(compared, 3) << kind;
  }
}

TEST(SurfaceHandles, PickingFindsTheHandleUnderThePointerAndTheNearerOfTwo) {
  const ViewGeometry g = view_geometry({}, kExtent.width, kExtent.height, kExtent.depth, 64, 48);
  // The default camera: voxel (x, y) is seen at pixel (x + 0.5, y + 0.5).
  const std::vector<glm::dvec3> handles{{10, 10, 30}, {40, 20, 5}, {10, 10, 4}};
  EXPECT_EQ(pick_handle(g, handles, 41.5, 20.0, 8), 1);
  EXPECT_EQ(pick_handle(g, handles, 10.5, 10.5, 8), 2) << "t = 4 is nearer the camera than t = 30";
  EXPECT_EQ(pick_handle(g, handles, 25, 40, 8), -1);
  EXPECT_EQ(pick_handle(g, {}, 10, 10, 8), -1);
}

TEST(SurfaceHandles, ADragKeepsTheHandleUnderThePointerOnEveryCamera) {
  for (const bool perspective : {false, true}) {
    for (const double azimuth : {0.0, 35.0, 90.0}) {
      Camera camera;
      camera.azimuth = azimuth;
      camera.elevation = 20;
      camera.zoom = 1.3;
      camera.perspective = perspective;
      const ViewGeometry g = view_geometry(camera, kExtent.width, kExtent.height, kExtent.depth, 80, 60);
      const glm::dvec3 start{12, 30, 25};
      double sx = 0;
      double sy = 0;
      ASSERT_TRUE(g.project(start, sx, sy));
      const glm::dvec3 to = drag_position(g, start, 7, -4, DragAxis::ViewPlane);
      double tx = 0;
      double ty = 0;
      ASSERT_TRUE(g.project(to, tx, ty));
      const std::string where =
          (perspective ? "perspective" : "orthographic") + std::string(" azimuth ") + std::to_string(azimuth);
      EXPECT_NEAR(tx, sx + 7, 1e-9) << where;
      EXPECT_NEAR(ty, sy - 4, 1e-9) << where;
      EXPECT_NEAR(glm::dot(to - start, g.forward), 0, 1e-9) << where << ": it stays at its depth";
    }
  }
  // Along t: the default camera's scale, up is later, x and y stay.
  const ViewGeometry g = view_geometry({}, kExtent.width, kExtent.height, kExtent.depth, 32, 24);
  expect_near(drag_position(g, {5, 6, 10}, 9, -3, DragAxis::Time), {5, 6, 10 + 3 * g.spacing}, 1e-12, "time");
  EXPECT_DOUBLE_EQ(g.spacing, 2.0);
}

TEST(SurfaceEditor, KeysMoveAndTiltTheSelectedOneAndTiltingBackIsExact) {
  SurfaceEditor editor({flat_plane(5)}, kExtent);
  ASSERT_EQ(editor.count(), 1U);
  const Surface start = editor.surface(0);
  editor.tilt(5);
  editor.tilt(5);
  EXPECT_GT(std::abs(editor.surface(0).plane.v.z), 0.1);
  editor.tilt(-5);
  editor.tilt(-5);
  EXPECT_EQ(editor.surface(0).plane.v, start.plane.v) << "tilting back is exact";
  editor.move_along_t(1, 39);
  editor.move_along_t(1, 39);
  EXPECT_EQ(editor.surface(0).plane.origin.z, 7.0);
  editor.move_along_t(100, 39);
  EXPECT_EQ(editor.surface(0).plane.origin.z, 39.0) << "a plane stays in the volume";
  // A single key: b makes a copy of it the back and selects it.
  const auto version = editor.version();
  editor.select_next();
  EXPECT_GT(editor.version(), version);
  ASSERT_EQ(editor.count(), 2U);
  EXPECT_EQ(editor.selected(), 1U);
  editor.move_along_t(-9, 39);
  EXPECT_EQ(editor.surface(0).plane.origin.z, 39.0);
  EXPECT_EQ(editor.surface(1).plane.origin.z, 30.0);
  editor.select_next();
  EXPECT_EQ(editor.selected(), 0U);
  // Playing loops at the ends.
  editor.play_step(1, 39);
  EXPECT_EQ(editor.surface(0).plane.origin.z, 0.0);
  editor.play_step(-1, 39);
  EXPECT_EQ(editor.surface(0).plane.origin.z, 39.0);
}

TEST(SurfaceEditor, TheMouseDragsHandlesOfTheSelectedOneOnly) {
  SurfaceEditor editor({bezier_3x3(5), flat_plane(30)}, kExtent);
  const ViewGeometry g = view_geometry({}, kExtent.width, kExtent.height, kExtent.depth, 64, 48);
  // The centre point (31.5, 23.5, 7): pixel (32, 24). Right button: along t.
  ASSERT_TRUE(editor.press(g, 32, 24, true));
  EXPECT_EQ(editor.dragged(), 4);
  editor.drag(g, 33, 14);
  editor.drag(g, 32, 12);
  editor.release();
  EXPECT_EQ(editor.dragged(), -1);
  expect_near(editor.surface(0).spline.points[4], {31.5, 23.5, 19}, 1e-12, "12 px up, 12 frames later");
  // Nothing under the pointer: no grab, nothing moves.
  EXPECT_FALSE(editor.press(g, 50, 5, false));
  editor.drag(g, 60, 10);
  expect_near(editor.surface(0).spline.points[2], {63.5, -0.5, 7}, 0, "untouched");
  // The back plane's top-left corner, dragged in the view plane after a tilt.
  editor.select_next();
  editor.tilt(10);
  const auto tilted = surface_handles(editor.surface(1), kExtent);
  ASSERT_TRUE(editor.press(g, 0.5, 0.5, false));
  editor.drag(g, 4.5, 2.5);
  const auto after = surface_handles(editor.surface(1), kExtent);
  expect_near(after[0], tilted[0] + glm::dvec3(4, 2, 0), 1e-9, "the dragged corner");
  expect_near(after[3], tilted[3], 1e-9, "the opposite corner of the tilted plane");
  // Dragging back restores it (each step starts from the press).
  editor.drag(g, 0.5, 0.5);
  const auto back = surface_handles(editor.surface(1), kExtent);
  for (int k = 0; k < 4; ++k) expect_near(back[k], tilted[k], 1e-9, "back " + std::to_string(k));
  editor.release();
  expect_near(editor.surface(0).spline.points[4], {31.5, 23.5, 19}, 1e-12, "the front kept its edit");
}

}  // namespace
}  // namespace stfx
