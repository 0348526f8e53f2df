#include "view/surface_editor.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace stfx {
namespace {

// v turned about the x axis: (0, L, 0) goes to (0, L cos, L sin).
glm::dvec3 rotated_about_x(const glm::dvec3& v, double degrees) {
  const double angle = degrees * std::numbers::pi / 180.0;
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  return {v.x, v.y * c - v.z * s, v.y * s + v.z * c};
}

}  // namespace

SurfaceEditor::SurfaceEditor(std::vector<Surface> keys, const VolumeExtent& extent) : extent_(extent) {
  keys_.reserve(keys.size());
  for (Surface& surface : keys) keys_.push_back({std::move(surface), 0.0});
}

void SurfaceEditor::select_next() {
  if (keys_.empty()) return;
  release();
  if (keys_.size() == 1) keys_.push_back(keys_.front());
  selected_ = (selected_ + 1) % keys_.size();
  ++version_;
}

Surface SurfaceEditor::surface(std::size_t k) const {
  Surface shown = keys_[k].base;
  if (shown.kind == SurfaceKind::Plane && keys_[k].tilt != 0.0) {
    shown.plane = plane_from_axes(shown.plane.origin, shown.plane.u, rotated_about_x(shown.plane.v, keys_[k].tilt));
  }
  return shown;
}

std::vector<Surface> SurfaceEditor::surfaces() const {
  std::vector<Surface> all;
  all.reserve(keys_.size());
  for (std::size_t k = 0; k < keys_.size(); ++k) all.push_back(surface(k));
  return all;
}

void SurfaceEditor::move_along_t(double dt, double limit) {
  if (keys_.empty()) return;
  Surface& base = current().base;
  stfx::move_along_t(base, extent_, dt);
  if (base.kind == SurfaceKind::Plane && limit >= 0) base.plane.origin.z = std::clamp(base.plane.origin.z, 0.0, limit);
  ++version_;
}

void SurfaceEditor::tilt(double degrees) {
  if (keys_.empty() || current().base.kind != SurfaceKind::Plane) return;
  current().tilt += degrees;
  ++version_;
}

void SurfaceEditor::play_step(double step, double last_frame) {
  if (keys_.empty()) return;
  move_along_t(step);
  const Surface shown = surface(selected_);
  std::optional<double> t;
  if (shown.kind == SurfaceKind::Plane) {
    t = shown.plane.origin.z;
  } else if (const auto centre = evaluate(shown, extent_, 0.5, 0.5)) {
    t = centre->z;
  }
  if (!t) return;
  if (*t > last_frame) stfx::move_along_t(current().base, extent_, -*t);
  if (*t < 0) stfx::move_along_t(current().base, extent_, last_frame - *t);
}

std::vector<glm::dvec3> SurfaceEditor::handles() const {
  if (keys_.empty()) return {};
  return surface_handles(surface(selected_), extent_);
}

void SurfaceEditor::settle(Key& key) const {
  if (key.base.kind != SurfaceKind::Plane || key.tilt == 0.0) return;
  key.base.plane =
      plane_from_axes(key.base.plane.origin, key.base.plane.u, rotated_about_x(key.base.plane.v, key.tilt));
  key.tilt = 0.0;
}

bool SurfaceEditor::press(const ViewGeometry& geometry, double px, double py, bool along_t, double radius) {
  release();
  const auto all = handles();
  const int picked = pick_handle(geometry, all, px, py, radius);
  if (picked < 0) return false;
  settle(current());
  dragged_ = picked;
  axis_ = along_t ? DragAxis::Time : DragAxis::ViewPlane;
  grabbed_at_ = all[static_cast<std::size_t>(picked)];
  pressed_ = current().base;
  press_x_ = px;
  press_y_ = py;
  ++version_;
  return true;
}

void SurfaceEditor::drag(const ViewGeometry& geometry, double px, double py) {
  if (dragged_ < 0) return;
  const glm::dvec3 to = drag_position(geometry, grabbed_at_, px - press_x_, py - press_y_, axis_);
  // A plane's corners all move with one of them: each position is reached
  // from the surface as it was at the press, so a drag's steps do not add
  // up errors and dragging back restores it.
  current().base = pressed_;
  move_handle(current().base, extent_, dragged_, to);
  ++version_;
}

}  // namespace stfx
