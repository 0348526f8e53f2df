// stfx: spatio-temporal video effects. The CLI edge: parse, dispatch, and turn
// every error into one line on stderr and an exit code (0 ok, 1 internal,
// 2 bad input or arguments).
#include <cstdio>
#include <exception>
#include <new>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "cli_common.h"
#include "commands.h"

namespace {

int run(int argc, char** argv) {
  using namespace stfx::cli;
  spdlog::set_pattern("stfx: %l: %v");
  CLI::App app{"stfx - spatio-temporal video effects (S-TFX): cut the video volume along planes"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "stfx 0.1.0");

  const std::vector<Command> commands = {add_info_command(app),   add_render_command(app),  add_planes_command(app),
                                         add_config_command(app), add_run_command(app),     add_backends_command(app),
                                         add_view_command(app),   add_preview_command(app), add_devices_command(app)};

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "stfx: %s (see stfx --help)\n", e.what());
    return kExitBadInput;
  }

  try {
    for (const Command& command : commands) {
      if (command.app->parsed()) return command.run();
    }
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "stfx: out of memory\n");
    return kExitInternal;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stfx: internal error: %s\n", e.what());
    return kExitInternal;
  }
  return kExitInternal;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (...) {  // nothing may escape main: one line and the internal-error code
    std::fputs("stfx: internal error\n", stderr);
    return stfx::cli::kExitInternal;
  }
}
