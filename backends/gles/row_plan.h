// Per output row, the CPU resampler's own decisions, so the GLES shader can
// reproduce them bit for bit: which pixels lie inside the volume [first,
// last] (the rest is background), which of those its fixed-point kernels take
// [a, b], and the 32.32 position each part walks from.
//
// resampler.cpp evaluates the border pixels in double and the interior in
// 32.32 fixed point started at pixel a; the two differ by up to ~1e-7 voxel,
// enough to move a nearest neighbour when a sample lands that close to a
// voxel boundary. The shader, which has neither doubles nor 64-bit integers,
// adds i * step to the base of the part pixel i is in: exact for the kernel
// part, exact at the ends of the border parts (their drift is < 1e-9 voxel a
// pixel, and border parts are a few pixels).
//
// The split itself comes from the resampler (row_span() in
// runtime/sampling/resampler.h): one piece of code decides it for both.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/plane.h"
#include "sampling/resampler.h"

namespace stfx::gles {

// Texels (RGBA32UI) per output row in the rows texture the shader reads:
// 0: (first, last, a, b); 1-2: left base; 3-4: kernel base; 5-6: right base,
// each base (x.lo, x.hi, y.lo, y.hi), (t.lo, t.hi, 0, 0), such that pixel i
// of the part is at base + i * step.
inline constexpr int kRowTexels = 7;

// 32.32 fixed point of `value`, rounded as the CPU kernels round (llround).
std::int64_t to_fixed(double value);

// Fills `words` (kRowTexels * 4 words per row, `height` rows) for a volume of
// w x h x d voxels and `channels` channels.
void plan_rows(const Plane& plane, Interpolation interpolation, int channels, int width, int height, int w, int h,
               int d, std::vector<std::uint32_t>& words);

}  // namespace stfx::gles
