// A clean plate for a fixed camera (issue 18: what shows where an object
// leaves a place): per pixel and channel, the temporal median of the frames
// in which the object's mask leaves the pixel free. A pixel the object
// covers in every frame takes the median of all frames (it has no free
// time); how many did is reported.
//
// The median of n values is the lower one, the ((n - 1) / 2)-th smallest:
// an integer, the same on every CPU. Computed by counting (256 bins), so a
// pixel costs O(frames + 256) whatever the values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "core/result.h"
#include "stv/frame.h"
#include "stv/volume.h"

namespace stfx {

struct CleanPlateStats {
  std::size_t never_free = 0;  // pixels the mask covers in every frame
};

// `mask`: empty (no object: the plain temporal median), or one byte per
// pixel per frame (depth frames of width x height, time order, rows packed),
// >= 128 where the object is. `out` is allocated to the volume's frame
// (width x height x channels). Fails (BadInput) when the mask's size does
// not match the volume.
Result<CleanPlateStats> clean_plate(const VolumeView& volume, std::span<const std::uint8_t> mask, Image& out,
                                    int threads = 1);

}  // namespace stfx
