// stfx backends: every renderer of the table, in the order `auto` tries
// them, available or not and why.
#include <cstdio>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "renderer_table.h"

namespace stfx::cli {

Command add_backends_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("backends", "List the renderers, in the order --renderer auto tries them");
  return {cmd, [] {
            std::printf("renderers (auto tries them in this order; null only by name):\n");
            for (const RendererEntry& entry : renderer_table()) {
              auto opened = entry.open();
              const std::string state = opened ? "available" : "not available: " + opened.error().message;
              std::printf("  %-9s %s\n            %s\n", entry.name, state.c_str(), entry.description);
              // Zero-copy camera input: what a technician checks on a new
              // gallery machine (the GPU driver decides it).
              if (opened) {
                std::string how;
                const bool imports = opened.value()->accepts_dmabuf(how);
                std::printf("            camera frames: %s (%s)\n", imports ? "imported as DMABUF" : "copied",
                            how.c_str());
              }
              // A device model's capacity and features, one indented line each.
              for (std::string rest = entry.details != nullptr ? entry.details : ""; !rest.empty();) {
                const std::size_t end = rest.find('\n');
                std::printf("            %s\n", rest.substr(0, end).c_str());
                rest = end == std::string::npos ? "" : rest.substr(end + 1);
              }
            }
            // Not probed: probing a window would open one on the gallery's display.
            std::printf(
                "presenters:\n  offscreen available\n            files (-o), no display\n"
                "  window    not probed (opened by --present window and stfx preview)\n"
                "            SDL2 with a GLES context: X11 or Wayland on a desktop, KMSDRM on a kiosk\n");
            return kExitOk;
          }};
}

}  // namespace stfx::cli
