// The libcamera: source and listing (spec: libcamera_options.h). With
// libcamera (STFX_HAVE_LIBCAMERA) these talk to one process-wide
// CameraManager; every call that can block (the manager's start, acquire,
// configure, buffer allocation, start, stop, release) runs on a worker
// thread and is waited for with a deadline, and frames are waited for with
// the read's deadline. Without libcamera each function fails with the reason.
//
// Ownership: a source owns its acquired camera, buffers and requests; the
// manager lives while any source or listing uses it. A call that misses its
// deadline is abandoned with what it holds (never freed under it).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/result.h"
#include "live_source.h"
#include "source_spec.h"

namespace stfx::capture {

struct LibcameraStreamFormat {
  std::string pixel_format;  // libcamera's name: "YUYV", "NV12", "MJPEG"
  bool supported = false;    // one the source converts
  std::vector<std::string> sizes;
};

struct LibcameraCameraInfo {
  std::string id;
  std::string model;
  std::string location;  // "front", "back", "external", or empty
  std::vector<LibcameraStreamFormat> formats;
};

// The cameras libcamera sees now (starting its manager, with a deadline).
Result<std::vector<LibcameraCameraInfo>> list_libcamera_cameras();

// The listing `stfx devices` prints.
std::string describe_libcamera_cameras(const std::vector<LibcameraCameraInfo>& cameras);

Result<std::unique_ptr<FrameSource>> open_libcamera_source(const SourceSpec& spec, const SourceOpenOptions& options);

// The supervisor's opener for a libcamera: spec (presence: the manager still
// lists the camera, which libcamera's hotplug keeps up to date).
Result<std::unique_ptr<LiveOpener>> make_libcamera_opener(const SourceSpec& spec, Clock& clock);

}  // namespace stfx::capture
