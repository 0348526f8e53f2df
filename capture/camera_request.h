// What a camera spec (v4l2:, libcamera:) may ask of the camera, read the same
// way for every camera source: the same keys, syntax and errors.
#pragma once

#include <optional>

#include "core/result.h"
#include "io/format.h"
#include "source_spec.h"
#include "v4l2/pixel_converter.h"

namespace stfx::capture {

struct CameraRequest {
  std::optional<Size2> size;        // size=WxH
  std::optional<double> fps;        // fps=F
  std::optional<PixelCode> format;  // format=yuyv|nv12|mjpeg|rgb24|bgr24|grey
};

// Reads size=, fps= and format= of `spec` into `request`.
Result<void> read_camera_request(const SourceSpec& spec, CameraRequest& request);

// The size frames are delivered at: the opener's (a fallback matching its
// primary), else the spec's size=, else the camera's own (width x height).
Size2 delivered_size(const CameraRequest& request, const SourceOpenOptions& open_options, int width, int height);

}  // namespace stfx::capture
