#include "libcamera/libcamera_options.h"

#include "spec_params.h"

namespace stfx::capture {

Result<LibcameraOptions> libcamera_source_options(const SourceSpec& spec) {
  STFX_TRY(check_known_params(spec, {"size", "fps", "format"}));
  LibcameraOptions options;
  options.id = spec.target;
  STFX_TRY(read_camera_request(spec, options));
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
