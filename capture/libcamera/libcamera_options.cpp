#include "libcamera/libcamera_options.h"

#include "io/binary_file.h"
#include "spec_params.h"

namespace stfx::capture {

Result<LibcameraOptions> libcamera_source_options(const SourceSpec& spec) {
  STFX_TRY(check_known_params(spec, {"size", "fps", "format"}));
  LibcameraOptions options;
  options.id = spec.target;
  auto size = size_param(spec, "size");
  if (!size) return size.error();
  options.size = *size;
  auto fps = number_param(spec, "fps", kMinFps, kMaxFps);
  if (!fps) return fps.error();
  options.fps = *fps;
  if (const std::string* format = spec.param("format")) {
    options.format = pixel_code_named(*format);
    if (!options.format) {
      return spec_error(spec,
                        "format=" + io::printable(*format) + " is not one of yuyv, nv12, mjpeg, rgb24, bgr24, grey");
    }
  }
  return options;
}

bool libcamera_available(std::string& why_not) {
#ifdef STFX_HAVE_LIBCAMERA
  why_not.clear();
  return true;
#else
  why_not = "this stfx was built without libcamera (no libcamera-dev headers found when it was configured)";
  return false;
#endif
}

}  // namespace stfx::capture
