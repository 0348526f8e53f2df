// The surface effect: the rolling buffer sampled on a surface file's
// surfaces (geometry/surface_file.h), one of its frames per output frame,
// cycling (loop or ping-pong). The file's third coordinate is the age in
// frames (0 = the newest): point (x, y, a) samples the ring at t = capacity -
// 1 - a; its x, y are the voxels of a frame of `size` (the buffer's by
// default), scaled to the buffer's frame. Its parameters are keyframed tracks (param(): "surface[K].t_black",
// "surface[K].points[N].age", ...), and with presence on, visitors push the
// bezier and nurbs control points near them deeper into the past: per
// control point an offset o, target = depth * max over visitors of weight *
// falloff(distance / radius), o += (target - o) (1 - exp(-dt / tau)), tau the
// attack while sinking and the relax while healing (Liquid Time's model).
// The points are recomputed only in frames where the surface changed, into a
// grid allocated once; nothing is allocated per frame.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/result.h"
#include "geometry/surface_file.h"
#include "geometry/surface_grid.h"
#include "live/effect.h"
#include "live/surface_settings.h"
#include "sampling/resampler.h"

namespace stfx {

class SurfaceEffect final : public Effect {
 public:
  static Result<std::unique_ptr<SurfaceEffect>> create(const SurfaceEffectConfig& config, SurfaceFile file,
                                                       Interpolation interpolation, int width, int height,
                                                       int capacity);
  Result<void> render(const RenderContext& ctx, Frame& out) override;
  void reset() override;
  double* param(const std::string& name) override;

  // Frame k's point at (u, v) as render() samples it now, in (x, y, age);
  // for tests.
  [[nodiscard]] std::optional<glm::dvec3> point(double u, double v) const;
  // The presence offset of key k's control point n (frames), for tests.
  [[nodiscard]] double offset(std::size_t key, std::size_t point) const;
  // Frames in which the points were recomputed so far.
  [[nodiscard]] long long refills() const { return refills_; }

 private:
  void step_presence(const PresenceSnapshot& presence, double dt);
  // The keys' parameters and offsets into the path's surfaces; true when
  // anything differs from the last frame's.
  bool apply();
  [[nodiscard]] int current_slice() const;

  SurfaceEffectConfig config_;
  SurfacePath path_;
  std::vector<Surface> animated_;            // what the tracks write; the path's keys are these plus offsets
  std::vector<std::vector<double>> offset_;  // per key, per control point (splines), frames
  std::vector<double> signature_;            // every number apply() wrote last frame
  std::vector<double> scratch_signature_;
  SurfaceGrid grid_;
  std::optional<Plane> plane_;  // the current frame, where it is exactly a plane (in voxels)
  PointMap map_;                // the file's (x, y, age) to the ring's voxels
  int width_ = 0;
  int height_ = 0;
  int capacity_ = 0;
  SampleSettings settings_;
  long long frame_ = 0;
  int filled_slice_ = -1;
  long long refills_ = 0;
};

}  // namespace stfx
