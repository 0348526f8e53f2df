// libcamera: in a build without libcamera: every entry point says why.
#include "libcamera/libcamera_options.h"
#include "libcamera/libcamera_source.h"
#include "spec_params.h"

namespace stfx::capture {

namespace {

Error unavailable(const std::string& what) {
  std::string why;
  (void)libcamera_available(why);
  return internal_error(what + ": " + why);
}

}  // namespace

Result<std::vector<LibcameraCameraInfo>> list_libcamera_cameras() {
  return unavailable("libcamera");
}

std::string describe_libcamera_cameras(const std::vector<LibcameraCameraInfo>& /*cameras*/) {
  return "";
}

Result<std::unique_ptr<FrameSource>> open_libcamera_source(const SourceSpec& spec, const SourceOpenOptions&) {
  return unavailable("source \"" + spec.text + "\"");
}

Result<std::unique_ptr<LiveOpener>> make_libcamera_opener(const SourceSpec& spec, Clock&) {
  return unavailable("source \"" + spec.text + "\"");
}

}  // namespace stfx::capture
