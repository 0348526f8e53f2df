// The per-pixel delay kernel shared by the time-map and Liquid-Time effects:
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

struct DelayRowArgs {
  const std::uint8_t* const* ages = nullptr;  // age-ordered frames (LiveVolume::ages())
  int max_age = 0;                            // ages[0..max_age] exist
  std::size_t row_offset = 0;                 // byte offset of this row in a frame
  int width = 0;
  int shutter = 1;  // frames averaged, >= 1
};

// delay[x] is in frames (any float; clamped to [0, max_age]).
void sample_delay_row(const DelayRowArgs& args, const float* delay, std::uint8_t* out);

// The same with delay = map[x] * scale + offset, the time map's form (no
// per-pixel temporary).
void sample_mapped_row(const DelayRowArgs& args, const float* map, float scale, float offset, std::uint8_t* out);

// A whole RGB frame of width x height (rows packed, as the frames in `ages`,
// ages[0..max_age]) at delay map[p] * scale + offset, averaged over
// `shutter` frames, rows shared by `threads`: the loop the time-map effect
// and every renderer that samples delays from memory use.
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
