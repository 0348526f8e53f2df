// The planes effect's settings ([scene.planes], docs/config.md), declared by
// the effect's module; control/config.h composes them into a piece's config.
#pragma once

#include <array>
#include <vector>

#include "core/enum_names.h"
#include "geometry/slicing.h"

namespace stfx {

// A sampling plane in (x, y, age): origin is the point at the output's top-left
// corner, u spans the output's full width and v its full height. The frame
// itself is origin (0, 0, age), u (1, 0, 0), v (0, 1, 0). The short form
// { age, tilt_x, tilt_y } is the plane through age `age` at the centre whose
// age grows by tilt_x across the width and tilt_y down the height.
struct PlaneConfig {
  std::array<double, 3> origin{0.0, 0.0, 0.0};
  std::array<double, 3> u{1.0, 0.0, 0.0};
  std::array<double, 3> v{0.0, 1.0, 0.0};
  // The short form's values when it was used (kept for animation and dump).
  bool short_form = true;
  double age = 0.0;
  double tilt_x = 0.0;
  double tilt_y = 0.0;
};

enum class PlaneMode { Fixed, Explicit, Parallel, Interpolate };
inline constexpr std::array<EnumName<PlaneMode>, 4> kPlaneModes{{{PlaneMode::Fixed, "fixed"},
                                                                 {PlaneMode::Explicit, "explicit"},
                                                                 {PlaneMode::Parallel, "parallel"},
                                                                 {PlaneMode::Interpolate, "interpolate"}}};

enum class PlaneCycle { Loop, PingPong };
inline constexpr std::array<EnumName<PlaneCycle>, 2> kPlaneCycles{
    {{PlaneCycle::Loop, "loop"}, {PlaneCycle::PingPong, "ping-pong"}}};

inline constexpr std::array<EnumName<AxesInterpolation>, 2> kAxesInterpolations{
    {{AxesInterpolation::Linear, "linear"}, {AxesInterpolation::Slerp, "slerp"}}};

struct PlanesConfig {
  PlaneMode mode = PlaneMode::Fixed;  // fixed (front only) | explicit | parallel | interpolate
  PlaneConfig front;
  PlaneConfig back;
  std::vector<PlaneConfig> planes;  // explicit: cycled one per output frame; interpolate: piecewise through them
  int slices = 60;                  // output frames per sweep (parallel, interpolate), 1..100000
  double step = 1.0;                // parallel: age step between slices along the normal
  AxesInterpolation axes = AxesInterpolation::Linear;  // linear | slerp (interpolate)
  bool constrain = false;                              // interpolate: keep every slice's t extent (--constrain-z)
  PlaneCycle cycle = PlaneCycle::Loop;                 // loop | ping-pong
};

}  // namespace stfx
