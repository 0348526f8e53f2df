// Sampling a volume at the points of a surface grid (geometry/surface_grid.h)
// with the planes' rules (sampling/resampler.h): a point inside the volume
// (VTK's tolerance) is interpolated with its neighbourhood clamped at the
// edges; a point outside, or a pixel without a point, gets the background.
// Points whose whole neighbourhood lies inside take the planes' fixed-point
// kernels (the same bytes a plane through that point gives, its position
// rounded to 1/65536 voxel); the rest take the generic path.
#pragma once

#include <cstdint>

#include "core/result.h"
#include "geometry/surface_grid.h"
#include "sampling/resampler.h"

namespace stfx {

// The points the fixed-point kernels take (inclusive bounds per axis, in
// 16.16 units) for a volume of w x h x d voxels: the rest inside the volume
// take the generic path. A device that follows the resampler (the GLES
// shader) asks here.
struct PointInterior {
  std::int32_t lo[3];
  std::int32_t hi[3];
};
PointInterior kernel_interior(Interpolation interpolation, int w, int h, int d);

// `out` must be allocated with the grid's size and the volume's channels.
// No allocation: safe on the per-frame path. Fails (BadInput) for a volume
// with an axis longer than kGridLimit voxels.
Result<void> resample_points(const VolumeView& volume, const SurfaceGrid& grid, Image& out,
                             const SampleSettings& settings);

}  // namespace stfx
