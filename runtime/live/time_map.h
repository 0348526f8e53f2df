// The time-map effect: every output pixel shows the rolling buffer at its own
// delay, read from a map image or a built-in generator.
//
// From map value v (0 = black .. 1 = white) to delay in frames:
//   invert:   v <- 1 - v
//   polarity: black-oldest (TouchDesigner's Time Machine): a = 1 - v
//             white-oldest:                                a = v
//             grey-now (After Effects' Time Displacement): a = (0.5 - v) / 0.5,
//               128 = no shift, darker = older, lighter = future, clamped to now
//   delay = gain * a * depth + offset, clamped to the buffer
// Generators give v: horizontal (0 at the left, 1 at the right), vertical (0 at
// the top), radial (1 at the centre, 0 at the corners), noise (smooth value
// noise), slit-scan (columns of slit_width pixels, one frame older per column
// from the right: the classic slit-scan of a moving camera line).
#pragma once

#include <memory>
#include <vector>

#include "core/result.h"
#include "live/effect.h"
#include "live/time_map_settings.h"
#include "stv/grey_map.h"

namespace stfx {

// The per-pixel age fraction a in [0, 1] (before gain, depth and offset) of a
// config at width x height; `image` is the loaded map when config.image is set.
Result<std::vector<float>> age_fractions(const TimeMapConfig& config, const GreyMap* image, int width, int height,
                                         int capacity);

class TimeMapEffect final : public Effect {
 public:
  static Result<std::unique_ptr<TimeMapEffect>> create(const TimeMapConfig& config, const GreyMap* image, int width,
                                                       int height, int capacity);
  Result<void> render(const RenderContext& ctx, Frame& out) override;
  double* param(const std::string& name) override;

 private:
  std::vector<float> fraction_;  // width x height
  int width_ = 0;
  int height_ = 0;
  double depth_ = 0.0;
  double gain_ = 1.0;
  double offset_ = 0.0;
  int shutter_ = 1;
};

}  // namespace stfx
