// Editing surfaces with a mouse in a volume view (thesis 3.2.3, interactive
// NURBS): the handles a surface offers, picking the one under the pointer,
// and where a drag takes it. The preview (`stfx preview`) is the user; this
// is the part that needs no window, so it is tested on its own.
//
// Handles, in voxel coordinates:
//   plane        its four corners: origin, origin + X u, origin + Y v and
//                origin + X u + Y v (X, Y the volume's frame size). Dragging
//                one corner moves it with the pointer, keeps the opposite
//                corner where it is and moves the two others half as far, so
//                the plane stays a plane and tilts about the fixed corner.
//   bezier/nurbs its control points, each moved on its own.
//   other kinds  none (heightfields, quadrics and meshes move along t only).
#pragma once

#include <vector>

#include <glm/vec3.hpp>

#include "geometry/surface.h"
#include "view/view.h"

namespace stfx {

std::vector<glm::dvec3> surface_handles(const Surface& surface, const VolumeExtent& extent);

// Puts handle `handle` (an index into surface_handles()) at `position`; out
// of range: nothing changes.
void move_handle(Surface& surface, const VolumeExtent& extent, int handle, const glm::dvec3& position);

// The whole surface `dt` frames later (earlier when negative), every kind: a
// plane's origin, control points, a heightfield's t_black and t_white, a
// mesh's vertices, a quadric's coefficients (F(x, y, t - dt), in its own
// space; a one-frame volume's unit space cannot move).
void move_along_t(Surface& surface, const VolumeExtent& extent, double dt);

// The handle whose image is nearest to (px, py), within `radius` pixels
// (ties: the one nearer the camera), or -1.
int pick_handle(const ViewGeometry& geometry, const std::vector<glm::dvec3>& handles, double px, double py,
                double radius);

enum class DragAxis {
  ViewPlane,  // in the plane through the handle facing the camera: it stays under the pointer
  Time,       // along t only: the pointer's upward motion, at the view's scale there, is later t
};

// Where a handle that was at `start` goes when the pointer has moved (dx, dy)
// pixels since the press.
glm::dvec3 drag_position(const ViewGeometry& geometry, const glm::dvec3& start, double dx, double dy, DragAxis axis);

}  // namespace stfx
