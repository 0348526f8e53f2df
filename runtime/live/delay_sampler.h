// The per-pixel delay kernel every renderer that samples delays from memory
// uses (software, VolumePro; the time-map and Liquid-Time effects ask them):
// output pixel p = the rolling buffer at p's own age d(p), interpolated
// linearly between the two nearest frames (no banding between time slices),
// optionally averaged over a shutter of K consecutive frames.
//
// Fixed point on purpose: d is rounded to 1/256 frame and the blend is integer,
// so a delay of exactly 0 copies the newest frame bit for bit, and the result
// is identical for every thread count and CPU.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stfx {

// A whole RGB frame of width x height (rows packed, as the frames in `ages`,
// ages[0..max_age]) at delay map[p] * scale + offset frames (any float;
// clamped to [0, max_age]; NaN is 0), averaged over `shutter` frames, rows
// shared by `threads`.
struct MappedFrame {
  const std::uint8_t* const* ages = nullptr;
  int max_age = 0;
  int width = 0;
  int height = 0;
  int shutter = 1;
};
void sample_mapped_frame(const MappedFrame& frame, const float* map, float scale, float offset, int threads,
                         std::uint8_t* out);

}  // namespace stfx
