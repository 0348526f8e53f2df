// Each subcommand registers its options on the CLI11 app and returns the
// function that runs it after parsing (its exit code).
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace stfx::cli {

using Runner = std::function<int()>;

struct Command {
  CLI::App* app = nullptr;  // owned by the parent CLI::App
  Runner run;
};

Command add_info_command(CLI::App& app);
Command add_render_command(CLI::App& app);
Command add_planes_command(CLI::App& app);
Command add_config_command(CLI::App& app);
Command add_run_command(CLI::App& app);
Command add_view_command(CLI::App& app);
Command add_backends_command(CLI::App& app);
Command add_preview_command(CLI::App& app);
Command add_devices_command(CLI::App& app);
Command add_segment_command(CLI::App& app);

}  // namespace stfx::cli
