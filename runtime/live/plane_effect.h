// The planes effect: the thesis's sampling planes on the rolling buffer.
// Planes are given in (x, y, age) with x, y normalised to the frame and age in
// frames (0 = newest), see control/config.h; here they become the
// resampler's voxel planes: x_voxel = x * W - 0.5, y_voxel = y * H - 0.5 (so
// pixel centres land on voxel centres) and t = capacity - 1 - age.
//
// Modes, one slice per output frame, cycling (loop or ping-pong):
//   fixed        the front plane, every frame
//   explicit     the listed planes in turn
//   parallel     the front plane stepped `step` frames along its normal toward
//                the past, `slices` steps
//   interpolate  front -> (listed planes) -> back in `slices` slices, axes
//                linear (the thesis) or slerp (rigid), optionally constrained to t
// Keyframed parameters (front.age, front.tilt_x, ..., step) are re-read every
// frame, so a piece can sweep a plane through time.
#pragma once

#include <memory>
#include <vector>

#include "core/result.h"
#include "geometry/plane.h"
#include "geometry/slicing.h"
#include "live/effect.h"
#include "live/plane_settings.h"
#include "sampling/resampler.h"

namespace stfx {

// A config plane as the resampler's plane for a W x H buffer of `capacity`
// frames and a W x H output.
Plane voxel_plane(const PlaneConfig& plane, int width, int height, int capacity);

class PlaneEffect final : public Effect {
 public:
  static Result<std::unique_ptr<PlaneEffect>> create(const PlanesConfig& config, Interpolation interpolation, int width,
                                                     int height, int capacity);
  Result<void> render(const RenderContext& ctx, Frame& out) override;
  void reset() override { frame_ = 0; }
  double* param(const std::string& name) override;

  // The plane the next render() samples (for tests and --save-planes).
  [[nodiscard]] Plane current_plane() const;

 private:
  struct ShortForm {
    double age = 0.0;
    double tilt_x = 0.0;
    double tilt_y = 0.0;
  };
  void refresh_keys() const;

  PlaneMode mode_ = PlaneMode::Fixed;
  PlanesConfig config_;
  ShortForm front_;
  ShortForm back_;
  double step_ = 1.0;
  SliceOptions options_;
  mutable std::vector<Plane> keys_;  // voxel planes, sized once, refreshed from the parameters
  int width_ = 0;
  int height_ = 0;
  int capacity_ = 0;
  int slices_ = 1;
  bool ping_pong_ = false;
  SampleSettings settings_;
  long long frame_ = 0;
};

}  // namespace stfx
