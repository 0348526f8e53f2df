#include "camera_request.h"

#include "io/binary_file.h"
#include "spec_params.h"

namespace stfx::capture {

Result<void> read_camera_request(const SourceSpec& spec, CameraRequest& request) {
  auto size = size_param(spec, "size");
  if (!size) return size.error();
  request.size = *size;
  auto fps = number_param(spec, "fps", kMinFps, kMaxFps);
  if (!fps) return fps.error();
  request.fps = *fps;
  if (const std::string* format = spec.param("format")) {
    request.format = pixel_code_named(*format);
    if (!request.format) {
      return spec_error(spec,
                        "format=" + io::printable(*format) + " is not one of yuyv, nv12, mjpeg, rgb24, bgr24, grey");
    }
  }
  return {};
}

Size2 delivered_size(const CameraRequest& request, const SourceOpenOptions& open_options, int width, int height) {
  if (open_options.size) return {open_options.size->first, open_options.size->second};
  if (request.size) return *request.size;
  return {width, height};
}

}  // namespace stfx::capture
