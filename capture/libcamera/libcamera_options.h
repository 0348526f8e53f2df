// libcamera:ID — a camera through libcamera (Debian 12 packages libcamera
// 0.0.3; built when its headers are found, STFX_WITH_LIBCAMERA).
//
//   ID           the camera's id as `stfx devices` lists it, or its index there
//                ("libcamera:0": the first camera)
//   size=WxH     asked of the camera (validate(): valid / adjusted / invalid,
//                logged), and the size of the frames delivered (scaled)
//   fps=F        asked through FrameDurationLimits where the camera takes it
//   format=F     yuyv | nv12 | mjpeg | rgb24 | bgr24 | grey (default: what
//                the camera proposes for video, when v4l2: converts it)
//
// Every call into libcamera has a deadline (libcamera_source.h): a camera
// that hangs is reported and closed, not waited for.
//
// This header needs no libcamera: the spec is checked the same way in every
// build, and a build without libcamera refuses libcamera: specs when opened.
#pragma once

#include <optional>
#include <string>

#include "camera_request.h"
#include "core/result.h"
#include "io/format.h"
#include "source_spec.h"
#include "v4l2/pixel_converter.h"

namespace stfx::capture {

struct LibcameraOptions : CameraRequest {
  std::string id;
};

Result<LibcameraOptions> libcamera_source_options(const SourceSpec& spec);

// Whether this build has libcamera:, and why not when it has not.
bool libcamera_available(std::string& why_not);

}  // namespace stfx::capture
