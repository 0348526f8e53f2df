// stfx devices: the cameras this machine has, as source specs with their
// formats, sizes and rates: V4L2 nodes (/dev/video*) and libcamera cameras.
#include <cstdio>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "libcamera/libcamera_options.h"
#include "libcamera/libcamera_source.h"
#include "v4l2/v4l2_source.h"

namespace stfx::cli {

Command add_devices_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("devices", "List the cameras (V4L2 and libcamera) with their formats");
  return {cmd, [] {
            auto layer = capture::v4l2::current_device_layer();
            const auto nodes = capture::list_v4l2_devices(*layer);
            if (nodes.empty()) {
              std::printf("v4l2: no /dev/video* nodes\n");
            } else {
              std::fputs(capture::describe_v4l2_devices(nodes).c_str(), stdout);
            }
            bool any = !nodes.empty();
            std::string why_not;
            if (!capture::libcamera_available(why_not)) {
              std::printf("libcamera: not available: %s\n", why_not.c_str());
            } else if (auto cameras = capture::list_libcamera_cameras(); !cameras) {
              std::printf("libcamera: %s\n", cameras.error().message.c_str());
            } else if (cameras->empty()) {
              std::printf("libcamera: no cameras\n");
            } else {
              any = true;
              std::fputs(capture::describe_libcamera_cameras(*cameras).c_str(), stdout);
            }
            if (any) std::printf("(a [source] spec is one of these, e.g. \"v4l2:/dev/video0?size=1280x720&fps=30\")\n");
            return kExitOk;
          }};
}

}  // namespace stfx::cli
