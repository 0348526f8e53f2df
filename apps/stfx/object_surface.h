// The surface effect on one object (stfx render --object MASK
// --object-effect surface:FILE): output frame k shows the object as the
// surface file's surface k cuts the volume, over the rest of frame k played
// flat. The clip and the object's mask are each held by renderers
// and sampled on the same surfaces: the sampled clip is the copy, the
// sampled mask its alpha (soft where the surface cuts the mask's edge; a YUV
// clip's mask has its chroma planes too, so each plane has its own alpha).
//
// Ownership: owns its renderers, their copies of the clip and the mask, and
// its frames; sample() allocates nothing after the first call.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "clip_renderers.h"
#include "core/memory_budget.h"
#include "core/result.h"
#include "geometry/surface_grid.h"
#include "io/load.h"
#include "sampling/frame_sampler.h"
#include "sampling/surface_frames.h"
#include "stv/clip.h"

namespace stfx::cli {

class ObjectOnSurface {
 public:
  // Reads `surface_file` (one surface per frame of the clip, its `between`
  // filling in), loads a second copy of `input` for renderers of
  // `renderer` (as --renderer names them) and holds `mask` (the clip's luma
  // size, every frame) beside it on renderers of the same kind.
  static Result<std::unique_ptr<ObjectOnSurface>> open(const std::string& renderer, const std::string& surface_file,
                                                       const std::string& input, const InputOptions& options,
                                                       const FrameRange& range, const Clip& clip,
                                                       const std::vector<std::uint8_t>& mask, int threads,
                                                       MemoryBudget& budget);

  // Frame k's copy and alpha (image(), alpha()).
  Result<void> sample(int k);
  [[nodiscard]] const Frame& image() const { return image_; }
  [[nodiscard]] const Frame& alpha() const { return alpha_; }  // one plane per image plane (Grey or YUV)

  ObjectOnSurface(const ObjectOnSurface&) = delete;
  ObjectOnSurface& operator=(const ObjectOnSurface&) = delete;
  ~ObjectOnSurface() = default;

 private:
  ObjectOnSurface() = default;

  ClipRenderers clip_renderers_;
  ClipRenderers mask_renderers_;
  std::unique_ptr<SurfacePath> clip_path_;
  std::unique_ptr<SurfacePath> mask_path_;
  std::unique_ptr<FrameSampler> clip_sampler_;
  std::unique_ptr<FrameSampler> mask_sampler_;
  std::unique_ptr<SurfaceFrames> clip_frames_;
  std::unique_ptr<SurfaceFrames> mask_frames_;
  Frame image_;
  Frame alpha_;
};

}  // namespace stfx::cli
