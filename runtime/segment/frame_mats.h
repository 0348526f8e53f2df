// A volume's frames as OpenCV images (stfx_segment's own helper; OpenCV
// stays out of the segment headers others include).
#pragma once

#include <opencv2/core.hpp>

#include "stv/volume.h"

namespace stfx {

// Frame t's luma (CV_8U): its only channel, or the RGB(A) channels' luma.
void frame_luma(const VolumeView& volume, int t, cv::Mat& out);

// Frame t in row order, all its channels (CV_8UC(channels)).
void frame_rows(const VolumeView& volume, int t, cv::Mat& out);

}  // namespace stfx
