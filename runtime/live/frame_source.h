// Where the live runtime's frames come from: files, procedural scenes, later
// cameras. Implementations live in capture/ (one folder per source); this
// header is the contract and includes no device headers.
//
// Ownership: open_source() (capture/sources.h) transfers a unique_ptr; the
// Frame given to next() is the caller's, allocate()d once to info().format, so
// a source in steady state allocates nothing per frame.
#pragma once

#include <string>
#include <string_view>

#include "core/result.h"
#include "stv/dmabuf_frame.h"
#include "stv/frame.h"

namespace stfx {

struct SourceInfo {
  // Negotiated when the source opens and fixed for its lifetime. The live
  // runtime works in 8-bit RGB: every source delivers ColourModel::Rgb.
  FrameFormat format;
  double fps = 25.0;        // the rate timestamps advance at (file rate or forced fps=)
  std::string description;  // "virtual:shapes 640x360 at 30 fps", "file:clip.mp4 (H.264 in MP4) looped"
  bool live = false;        // a camera: frames come when they come (files and virtual scenes: false)
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  [[nodiscard]] virtual const SourceInfo& info() const = 0;
  // Fills `frame` with the next frame and `timestamp` with its time in seconds
  // since the stream started (frame index / fps for replays; strictly
  // increasing, also across loops and fallbacks). Returns false at the end of
  // the stream; a failure is an Error value, never an exception.
  virtual Result<bool> next(Frame& frame, double& timestamp) = 0;
  // What the frames come from now, for the status page: the description, or
  // (a supervised camera) the camera or its fallback, whichever is playing.
  [[nodiscard]] virtual std::string_view now_playing() const { return info().description; }
};

// Optional second face of a FrameSource (find it with dynamic_cast): the
// camera's buffers as DMABUF, so a GPU backend can import a frame without a
// CPU copy. next() still fills the RGB frame: this is an addition, never a
// replacement, and every consumer works without it.
class DmabufSource {
 public:
  virtual ~DmabufSource() = default;
  // Exports the buffers (once). False, with the reason, when the driver or
  // the pixel format cannot (MJPEG is compressed; EXPBUF unsupported): the
  // consumer then uses the copied RGB frame, the copy fallback.
  virtual bool enable_dmabuf(std::string& why) = 0;
  // The buffer behind the frame last delivered, held (not requeued) until the
  // next read; nullptr when export is off or that frame did not come from the
  // camera (a fallback frame).
  [[nodiscard]] virtual const DmabufFrame* current_dmabuf() const = 0;
};

}  // namespace stfx
