// From the planes of a file (or --front/--back) to the N sampling planes of a
// render: the thesis's modes (3.3, 5.4.2-5.4.4, 4.7).
#pragma once

#include <string>
#include <vector>

#include "core/result.h"
#include "geometry/plane.h"

namespace stfx {

enum class SliceMode {
  Explicit,     // one output frame per given plane
  Parallel,     // N planes parallel to the front, origins spaced front -> back
  Interpolate,  // N planes, origin and axes interpolated front -> back
};

enum class AxesInterpolation {
  Linear,  // the thesis's naive component-wise interpolation
  Slerp,   // rotation interpolated (quaternion slerp), axis lengths linearly: the plane stays rigid
};

struct SliceOptions {
  SliceMode mode = SliceMode::Explicit;
  int slices = 0;  // N; 0 = not given
  AxesInterpolation axes = AxesInterpolation::Linear;
  bool constrain_t = false;  // origins advance along t only (thesis 5.4.4)
};

// keys: the front plane first, the back plane last, more planes in between
// make the path piecewise. Slices not given: explicit gives one frame per key;
// parallel/interpolate take one slice per frame of the front-back distance
// along t (normal speed). Errors are BadInput, worded for the CLI.
Result<std::vector<Plane>> make_slices(const std::vector<Plane>& keys, const SliceOptions& options);

// Slice k of `slices` of the same path, computed alone (the live runtime
// animates the keys and needs only the current slice). `keys` as make_slices
// checked them: non-empty, and for one key the mode is parallel.
Plane slice_plane(const std::vector<Plane>& keys, const SliceOptions& options, int slices, int k);

// The rigid interpolation of --axes slerp between two planes at s in [0, 1].
Plane slerp_plane(const Plane& a, const Plane& b, double s);
// The thesis's linear interpolation of origin, axes and normal.
Plane lerp_plane(const Plane& a, const Plane& b, double s);

}  // namespace stfx
