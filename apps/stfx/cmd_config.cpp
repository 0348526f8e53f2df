// stfx config check FILE: validate a piece's config ("FILE: ok (N scenes)").
// stfx config dump FILE: print the effective config as TOML, every default
// written out. A bad config is one line "stfx: FILE:LINE:COLUMN: ..." and
// exit 2 (docs/config.md).
#include <cstdio>
#include <memory>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "control/config.h"

namespace stfx::cli {

namespace {

struct ConfigArguments {
  std::string file;
  CLI::App* check = nullptr;
  CLI::App* dump = nullptr;
};

int run_config(const ConfigArguments& args) {
  auto config = load_config(args.file);
  if (!config) return report(config.error());
  if (args.dump != nullptr && args.dump->parsed()) {
    const std::string text = dump_config(*config);
    if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0)
      return report(internal_error("cannot write the config to stdout"));
    return kExitOk;
  }
  if (auto files = check_config_files(*config); !files) return report(files.error());
  const std::size_t scenes = config->scenes.size();
  std::printf("%s: ok (%zu scene%s)\n", args.file.c_str(), scenes, scenes == 1 ? "" : "s");
  return kExitOk;
}

}  // namespace

Command add_config_command(CLI::App& app) {
  auto args = std::make_shared<ConfigArguments>();
  CLI::App* sub = app.add_subcommand("config", "Check a piece's TOML config, or print it with every default");
  sub->require_subcommand(1);
  args->check = sub->add_subcommand("check", "Validate a config: prints 'FILE: ok (N scenes)' or the first problem");
  args->check->add_option("FILE", args->file, "the piece's .toml config")->required();
  args->dump = sub->add_subcommand("dump", "Print the effective config as TOML, every default written out");
  args->dump->add_option("FILE", args->file, "the piece's .toml config")->required();
  return {sub, [args] { return run_config(*args); }};
}

}  // namespace stfx::cli
