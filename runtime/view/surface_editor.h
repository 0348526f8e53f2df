// What `stfx preview` edits: the key surfaces of a surface file, or the
// planes of a plane file as plane surfaces, one of them selected (the front
// first; a key cycles through them). Keys move the selected one along t and
// tilt a plane; the mouse drags its handles (view/surface_handles.h).
//
// A plane's tilt is kept apart from the rest of its state and applied last,
// so that tilting back and forth returns exactly to where it started.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "geometry/surface.h"
#include "view/surface_handles.h"
#include "view/view.h"

namespace stfx {

class SurfaceEditor {
 public:
  SurfaceEditor(std::vector<Surface> keys, const VolumeExtent& extent);

  [[nodiscard]] std::size_t count() const { return keys_.size(); }
  [[nodiscard]] std::size_t selected() const { return selected_; }
  // The next key (the back after the front, then the front again). With a
  // single key, a copy of it becomes the back first.
  void select_next();
  // Key k as edited.
  [[nodiscard]] Surface surface(std::size_t k) const;
  [[nodiscard]] std::vector<Surface> surfaces() const;
  // Bumped by every change: callers redraw and resample when it moves.
  [[nodiscard]] std::uint64_t version() const { return version_; }

  // The selected key `dt` frames along t. A plane's origin stays in [0,
  // limit] (the volume's frames) when `limit` >= 0.
  void move_along_t(double dt, double limit = -1);
  // Tilts the selected key about the x axis by `degrees` (planes only).
  void tilt(double degrees);
  // One step of the played video: the selected key `step` frames along t,
  // looping to the other end when its t (a plane's origin's, another
  // kind's at the frame centre) leaves [0, last_frame].
  void play_step(double step, double last_frame);

  // The selected key's handles (for drawing), and the one being dragged (-1: none).
  [[nodiscard]] std::vector<glm::dvec3> handles() const;
  [[nodiscard]] int dragged() const { return dragged_; }

  // A press at view position (px, py) grabs the selected key's handle
  // under it (within `radius` pixels); the right button or Shift drags along
  // t, the left in the view plane. True when a handle was grabbed.
  bool press(const ViewGeometry& geometry, double px, double py, bool along_t, double radius = 8.0);
  void drag(const ViewGeometry& geometry, double px, double py);
  void release() { dragged_ = -1; }

 private:
  struct Key {
    Surface base;
    double tilt = 0;  // degrees about x, planes only
  };
  Key& current() { return keys_[selected_]; }
  // Folds a plane's tilt into its base (before a drag moves its corners).
  void settle(Key& key) const;

  std::vector<Key> keys_;
  VolumeExtent extent_;
  std::size_t selected_ = 0;
  std::uint64_t version_ = 0;
  int dragged_ = -1;
  DragAxis axis_ = DragAxis::ViewPlane;
  glm::dvec3 grabbed_at_{0};
  Surface pressed_;  // the dragged key as it was at the press
  double press_x_ = 0;
  double press_y_ = 0;
};

}  // namespace stfx
