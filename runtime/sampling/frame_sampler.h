// Output frames of a clip along sampling planes, in the colour model the
// output wants, sampled through the renderers that hold the clip's
// components (render/renderer.h: software, GLES, VolumePro alike). YUV clips
// are sampled per component: the chroma volumes on the plane mapped into
// their half-resolution space (thesis 3.1), at half size for YUV outputs
// (nothing converted, nothing lost) or at every output pixel for RGB outputs.
//
// Ownership: the renderers are borrowed and outlive the sampler.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "core/result.h"
#include "geometry/plane.h"
#include "geometry/surface_grid.h"
#include "render/renderer.h"
#include "sampling/resampler.h"
#include "stv/frame.h"

namespace stfx {

class FrameSampler {
 public:
  // `components`: one renderer per plane of `source` (1 for grey/RGB/RGBA;
  // Y, U, V for YUV 4:2:0), each holding that component's volume.
  // `background_level` is a grey level in RGB terms (YUV components get its
  // Y and neutral chroma).
  FrameSampler(std::vector<Renderer*> components, const FrameFormat& source, const FrameFormat& output,
               Interpolation interpolation, std::uint8_t background_level, int threads);

  [[nodiscard]] const FrameFormat& output_format() const { return output_; }
  // Bytes of the scratch frame the constructor allocates for a conversion
  // from `source` to `output` (0 when the models agree): for memory budgets.
  static std::uint64_t scratch_bytes(const FrameFormat& source, const FrameFormat& output);

  // `plane` is in the coordinates of the clip's full-resolution component.
  // `out` must be allocate()d to output_format(). No allocation per call
  // (on the software renderer). Fails only when a renderer fails.
  Result<void> sample(const Plane& plane, Frame& out);

  // The same on a surface (geometry/surface_grid.h): `luma` holds the points
  // of the output's pixels in the coordinates of the clip's full-resolution
  // component; `chroma`, for YUV clips whose output needs chroma, the points
  // of chroma_size()'s pixels in the chroma components' coordinates
  // (SurfacePath::fill with PointMap::component(2, 2)).
  Result<void> sample(const SurfaceGrid& luma, const SurfaceGrid* chroma, Frame& out);
  // The chroma grid's size: half the output's (rounded up) for YUV outputs, the output's
  // for RGB(A) outputs of YUV clips, 0 x 0 where no chroma is sampled.
  [[nodiscard]] std::pair<int, int> chroma_size() const;

 private:
  std::vector<Renderer*> components_;
  FrameFormat source_;
  FrameFormat output_;
  SampleSettings luma_settings_;
  SampleSettings chroma_settings_;
  // Writes the luma-only output (grey from a YUV clip's Y) from scratch_.
  void grey_from_luma(Frame& out) const;
  Frame scratch_;  // sampled in the clip's own model when a conversion follows
  bool convert_ = false;
};

}  // namespace stfx
