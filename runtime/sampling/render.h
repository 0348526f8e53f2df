// Renders output frames of a Clip along sampling planes, in the colour model
// the output wants. YUV clips are sampled per component: the chroma volumes
// on the plane mapped into their half-resolution space (thesis 3.1), at half
// size for YUV outputs (nothing converted, nothing lost) or at every output
// pixel for RGB outputs.
#pragma once

#include <cstdint>

#include "geometry/plane.h"
#include "sampling/resampler.h"
#include "stv/clip.h"
#include "stv/frame.h"

namespace stfx {

class FrameRenderer {
 public:
  // `clip` is borrowed and must outlive the renderer. `background_level` is a
  // grey level in RGB terms (YUV components get its Y and neutral chroma).
  FrameRenderer(const Clip& clip, FrameFormat output, Interpolation interpolation, std::uint8_t background_level,
                int threads);

  [[nodiscard]] const FrameFormat& output_format() const { return output_; }

  // `plane` is in the coordinates of the clip's full-resolution component.
  // `out` must be allocate()d to output_format(). No allocation per call.
  void render(const Plane& plane, Frame& out);

 private:
  const Clip& clip_;
  FrameFormat output_;
  SampleSettings luma_settings_;
  SampleSettings chroma_settings_;
  Frame scratch_;  // sampled in the clip's own model when a conversion follows
  bool convert_ = false;
};

}  // namespace stfx
