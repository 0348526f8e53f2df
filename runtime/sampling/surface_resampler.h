// Sampling a volume at the points of a surface grid (geometry/surface_grid.h)
// with the planes' rules (sampling/resampler.h): a point inside the volume
// (VTK's tolerance) is interpolated with its neighbourhood clamped at the
// edges; a point outside, or a pixel without a point, gets the background.
// Points whose whole neighbourhood lies inside take the planes' fixed-point
// kernels (the same bytes a plane through that point gives, its position
// rounded to 1/65536 voxel); the rest take the generic path.
#pragma once

#include "core/result.h"
#include "geometry/surface_grid.h"
#include "sampling/resampler.h"

namespace stfx {

// `out` must be allocated with the grid's size and the volume's channels.
// No allocation: safe on the per-frame path. Fails (BadInput) for a volume
// with an axis longer than kGridLimit voxels.
Result<void> resample_points(const VolumeView& volume, const SurfaceGrid& grid, Image& out,
                             const SampleSettings& settings);

}  // namespace stfx
