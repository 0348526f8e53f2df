// A render's frames along a surface path (geometry/surface_grid.h), sampled
// through a FrameSampler: the grids (luma, and chroma for YUV clips) are
// allocated once, each frame's points computed into them, and frames that
// are exactly planes go to the plane kernels.
//
// Ownership: the path and the sampler are borrowed and outlive this.
#pragma once

#include <cstdint>

#include "core/result.h"
#include "geometry/surface_grid.h"
#include "sampling/frame_sampler.h"

namespace stfx {

class SurfaceFrames {
 public:
  SurfaceFrames(SurfacePath& path, FrameSampler& sampler, int threads);

  // Bytes of the grids a sampler of `output` (from `source`) needs: for
  // memory budgets.
  static std::uint64_t grid_bytes(const FrameFormat& source, const FrameFormat& output);

  // Frame k of the path into `out` (allocated to the sampler's output format).
  Result<void> sample(int k, Frame& out);

  // Frames that took the plane kernels so far.
  [[nodiscard]] int plane_frames() const { return plane_frames_; }

 private:
  SurfacePath& path_;
  FrameSampler& sampler_;
  int threads_;
  SurfaceGrid luma_;
  SurfaceGrid chroma_;
  double chroma_du_ = 0.0;
  double chroma_dv_ = 0.0;
  int plane_frames_ = 0;
};

}  // namespace stfx
