#include "segment/frame_mats.h"

#include <cstring>

#include <opencv2/imgproc.hpp>

namespace stfx {

void frame_rows(const VolumeView& volume, int t, cv::Mat& out) {
  out.create(volume.height, volume.width, CV_8UC(volume.channels));
  const std::size_t row_bytes = static_cast<std::size_t>(volume.width) * volume.channels;
  for (int y = 0; y < volume.height; ++y) {
    std::uint8_t* row = out.ptr<std::uint8_t>(y);
    if (volume.rows()) {
      std::memcpy(row, volume.frames[t] + volume.voxel_offset(0, y), row_bytes);
      continue;
    }
    for (int x = 0; x < volume.width; x += volume.strip_width) {
      std::memcpy(row + static_cast<std::size_t>(x) * volume.channels, volume.frames[t] + volume.voxel_offset(x, y),
                  static_cast<std::size_t>(volume.strip_width) * volume.channels);
    }
  }
}

void frame_luma(const VolumeView& volume, int t, cv::Mat& out) {
  if (volume.channels == 1) {
    frame_rows(volume, t, out);
    return;
  }
  cv::Mat rows;
  frame_rows(volume, t, rows);
  if (volume.channels == 2) {
    cv::extractChannel(rows, out, 0);
  } else {
    cv::cvtColor(rows, out, volume.channels == 3 ? cv::COLOR_RGB2GRAY : cv::COLOR_RGBA2GRAY);
  }
}

}  // namespace stfx
