// Frames as they travel between readers, the resampler and writers.
//
// An interleaved frame (grey, RGB, RGBA) is one plane of `channels` bytes per
// pixel. A YUV 4:2:0 frame keeps Y, U and V as three planes, the chroma ones at
// half size rounded up, so YUV sources are resampled without ever being
// converted (thesis 3.1: three volumes).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace stfx {

enum class ColourModel { Grey, GreyAlpha, Rgb, Rgba, Yuv420 };

std::string to_string(ColourModel model);

struct PlaneLayout {
  int width = 0;
  int height = 0;
  int channels = 1;
  // Bytes per channel sample: the pixel type is a parameter of the layout.
  // Every reader, kernel and writer handles 1 (8 bit) today; 16-bit volumes
  // will set 2 and get their own kernels.
  int sample_bytes = 1;
  [[nodiscard]] std::size_t row_bytes() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(channels) *
           static_cast<std::size_t>(sample_bytes);
  }
  [[nodiscard]] std::size_t bytes() const { return row_bytes() * static_cast<std::size_t>(height); }
  bool operator==(const PlaneLayout&) const = default;
};

struct FrameFormat {
  int width = 0;   // luma / picture width
  int height = 0;  // luma / picture height
  ColourModel model = ColourModel::Rgb;

  [[nodiscard]] int plane_count() const { return model == ColourModel::Yuv420 ? 3 : 1; }
  [[nodiscard]] PlaneLayout plane(int index) const;
  [[nodiscard]] std::size_t frame_bytes() const;
  [[nodiscard]] int channels() const;  // of the interleaved plane (1 for YUV)
  bool operator==(const FrameFormat&) const = default;
};

// Interleaved 8-bit pixels, rows packed (stride = width * channels).
struct Image {
  PlaneLayout layout;
  std::vector<std::uint8_t> pixels;

  void allocate(PlaneLayout new_layout) {
    layout = new_layout;
    pixels.resize(layout.bytes());
  }
  [[nodiscard]] std::uint8_t* row(int y) { return pixels.data() + static_cast<std::size_t>(y) * layout.row_bytes(); }
  [[nodiscard]] const std::uint8_t* row(int y) const {
    return pixels.data() + static_cast<std::size_t>(y) * layout.row_bytes();
  }
};

struct Frame {
  FrameFormat format;
  std::array<Image, 3> planes;

  // Sizes every plane for `new_format`; reuses the buffers when they fit.
  void allocate(const FrameFormat& new_format);
};

// Channel count for an interleaved model; YUV420 gives 1 (per plane).
int channels_of(ColourModel model);
// The interleaved model of 1, 2, 3 or 4 channels (more: RGBA, the first four kept).
ColourModel model_for_channels(int channels);

}  // namespace stfx
