// Camera pixels to the runtime's 8-bit RGB frames, shared by the V4L2 and
// libcamera sources: YUYV, NV12, GREY and RGB24/BGR24 through libswscale
// (converted and scaled in one pass), MJPEG through libjpeg-turbo (decoded to
// RGB, then scaled when the frame size asks for it). Everything is set up at
// create(); convert() allocates nothing of ours per frame.
//
// Ownership: the converter owns its swscale context and JPEG decoder.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/result.h"
#include "scaler.h"
#include "stv/frame.h"

struct SwsContext;

namespace stfx::capture {

// V4L2 fourccs of the pixel formats the sources take (linux/videodev2.h
// values, so that this header needs no kernel headers).
enum class PixelCode { Yuyv, Nv12, Mjpeg, Rgb24, Bgr24, Grey };

std::uint32_t v4l2_fourcc_of(PixelCode code);
std::optional<PixelCode> pixel_code_of_v4l2(std::uint32_t fourcc);
// "yuyv", "nv12", "mjpeg", "rgb24", "bgr24", "grey": the spec's format= names.
const char* pixel_code_name(PixelCode code);
std::optional<PixelCode> pixel_code_named(const std::string& name);
// "YUYV" from a fourcc (printable characters only).
std::string fourcc_text(std::uint32_t fourcc);

struct PixelLayout {
  PixelCode code = PixelCode::Yuyv;
  int width = 0;
  int height = 0;
  std::uint32_t bytes_per_line = 0;  // of the first plane; 0: packed (and for MJPEG)
};

class PixelConverter {
 public:
  // Frames of `in` to RGB frames of `out_width` x `out_height`. `what` names
  // the source in errors.
  static Result<PixelConverter> create(const PixelLayout& in, int out_width, int out_height, const std::string& what);

  PixelConverter(PixelConverter&&) noexcept;
  PixelConverter& operator=(PixelConverter&&) noexcept;
  ~PixelConverter();

  // Converts one buffer of `bytes` bytes into `out` (allocate()d to the
  // output format: a no-op when it is). False, with the reason, for a buffer
  // that cannot be a frame: too short, or a JPEG that does not decode (a
  // transient fault: the next frame may be fine).
  bool convert(const std::uint8_t* data, std::size_t bytes, Frame& out, std::string& why);

  // Bytes a raw frame of this layout needs (0 for MJPEG).
  [[nodiscard]] std::size_t frame_bytes() const { return frame_bytes_; }
  [[nodiscard]] const FrameFormat& output() const { return out_; }

 private:
  struct State;
  explicit PixelConverter(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
  FrameFormat out_;
  std::size_t frame_bytes_ = 0;
};

}  // namespace stfx::capture
