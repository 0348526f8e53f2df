// Colour conversions between the models of stfx frames.
//
// YUV is BT.601 limited range ("studio swing": Y 16..235, U/V 16..240),
// the convention of QCIF, YUV4MPEG2 and MPEG video:
//   R = 1.164 (Y-16)                + 1.596 (V-128)
//   G = 1.164 (Y-16) - 0.392 (U-128) - 0.813 (V-128)
//   B = 1.164 (Y-16) + 2.017 (U-128)
// RGB -> YUV is the inverse; 4:2:0 chroma is the mean of each 2x2 block.
// Grey is full-range luma: 0.299 R + 0.587 G + 0.114 B; grey from YUV is
// the Y plane expanded to full range; grey to YUV the reverse.
#pragma once

#include <cstdint>

#include "stv/frame.h"

namespace stfx {

void yuv_to_rgb(std::uint8_t y, std::uint8_t u, std::uint8_t v, std::uint8_t* rgb);
void rgb_to_yuv(const std::uint8_t* rgb, std::uint8_t& y, std::uint8_t& u, std::uint8_t& v);
std::uint8_t rgb_to_grey(const std::uint8_t* rgb);
std::uint8_t grey_to_y(std::uint8_t grey);
std::uint8_t y_to_grey(std::uint8_t y);

// Converts `in` into `out` (already allocate()d to the wanted format, same
// width and height). Same model: plain copy. No allocation. `threads` share
// the conversion to YUV (the bytes do not depend on it).
void convert_frame(const Frame& in, Frame& out, int threads = 1);

// RGB pixels from Y, U, V planes of the same size (chroma already at full
// resolution), `count` pixels, into `channels` (3 or 4; alpha 255) per pixel.
void yuv_planes_to_rgb(const std::uint8_t* y, const std::uint8_t* u, const std::uint8_t* v, std::uint8_t* out,
                       int count, int channels);

}  // namespace stfx
