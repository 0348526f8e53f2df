// v4l2:/dev/videoN — a V4L2 camera (single-planar video capture with mmap
// streaming: every UVC webcam, most capture cards).
//
//   size=WxH     asked of the driver, and the size of the frames delivered
//                (scaled when the driver gives another); default: the
//                driver's current size
//   fps=F        asked of the driver (VIDIOC_S_PARM); default: the driver's rate
//   format=F     yuyv | nv12 | mjpeg | rgb24 | bgr24 | grey; default: the
//                first the camera offers at the size and rate, in that order
//   buffers=N    mmap buffers in the queue, 2..16 (default 4)
//
// Negotiation is logged once per open like libcamera's validate(): "valid"
// when the driver took the request as is, "adjusted" naming what it changed,
// an error ("invalid") when it cannot be met (a format the camera lacks).
// Reads poll with the caller's deadline (1 s from next()). The buffers can be
// exported as DMABUF (DmabufSource) for a GPU importer; the RGB frame is
// always filled too (the copy fallback).
//
// Ownership: the source owns its fd, mappings and exported fds, and holds the
// device layer it was opened with.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "camera_request.h"
#include "core/result.h"
#include "io/format.h"
#include "live_source.h"
#include "source_spec.h"
#include "v4l2/pixel_converter.h"
#include "v4l2/v4l2_device.h"

namespace stfx::capture {

struct V4l2Options : CameraRequest {
  std::string path;
  unsigned buffers = 4;
};

// Checks every parameter of a v4l2: spec (used by parse_source_spec too).
Result<V4l2Options> v4l2_source_options(const SourceSpec& spec);

// Opens the camera through `layer`. `absent`: the node is not there or went
// away (worth waiting for). `negotiation`: the one-line report, for the caller
// to log; `adjusted`: whether the driver changed the request.
Result<std::unique_ptr<LiveSource>> open_v4l2(const V4l2Options& options, const SourceOpenOptions& open_options,
                                              std::shared_ptr<v4l2::DeviceLayer> layer, bool& absent,
                                              std::string& negotiation, bool& adjusted);

// open_source() for v4l2: (the current device layer; negotiation logged).
Result<std::unique_ptr<FrameSource>> open_v4l2_source(const SourceSpec& spec, const SourceOpenOptions& options);

// The supervisor's opener for a v4l2: spec, on `layer` (logs the negotiation
// the first time and whenever it comes out differently).
std::unique_ptr<LiveOpener> make_v4l2_opener(const SourceSpec& spec, std::shared_ptr<v4l2::DeviceLayer> layer);

// ---- stfx devices ---------------------------------------------------------

struct V4l2FrameSize {
  int width = 0;
  int height = 0;
  std::vector<double> rates;  // frames per second; empty: the driver does not say
  std::string range;          // a stepwise/continuous range, as text (then width/height are its maximum)
};

struct V4l2FormatInfo {
  std::uint32_t fourcc = 0;
  std::string description;
  bool supported = false;  // one the source converts
  std::vector<V4l2FrameSize> sizes;
};

struct V4l2DeviceInfo {
  std::string path;
  std::string card;
  std::string driver;
  std::string bus;
  bool capture = false;  // a single-planar streaming capture node (metadata nodes are not)
  std::string problem;   // why it cannot be used or listed, when it cannot
  std::vector<V4l2FormatInfo> formats;
};

std::vector<V4l2DeviceInfo> list_v4l2_devices(v4l2::DeviceLayer& layer);

// The listing `stfx devices` prints: one line per node, one per format.
std::string describe_v4l2_devices(const std::vector<V4l2DeviceInfo>& devices);

}  // namespace stfx::capture
