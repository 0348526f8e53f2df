// stfx: spatio-temporal video effects. The CLI edge: parse, dispatch, and turn
// every error into one line on stderr and an exit code (0 ok, 1 internal,
// 2 bad input or arguments).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "cli_common.h"
#include "cli_docs.h"
#include "commands.h"
#include "sampling/resampler.h"

namespace {

constexpr const char* kVersion = "stfx 0.1.0";

// Edit distance (insertions, deletions, substitutions).
std::size_t distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// " (did you mean 'render'?)" when a name is within a third of the word's length.
std::string nearest_hint(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& name : names) {
    const std::size_t d = distance(word, name);
    if (d < best_distance || (name.rfind(word, 0) == 0 && !word.empty())) {
      best = name;
      best_distance = name.rfind(word, 0) == 0 ? 0 : d;
    }
  }
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

std::string join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string out;
  for (const std::string& part : parts) out += (out.empty() ? "" : separator) + part;
  return out;
}

// STFX_KERNELS=portable runs the portable (Highway) kernels alone, what an
// arm CPU runs, and STFX_KERNELS=avx2 holds every kernel to AVX2: the bytes
// are the same (tests pin them), so this is for comparing speed and for
// checking that on a machine with both. False (after one line) on any other value.
bool limit_kernels_from_environment() {
  const char* value = std::getenv("STFX_KERNELS");
  if (value == nullptr || stfx::limit_kernels_by_name(value)) return true;
  std::fprintf(stderr, "stfx: STFX_KERNELS: unknown value '%s' (portable or avx2)\n", value);
  return false;
}

int run(int argc, char** argv) {
  using namespace stfx::cli;
  spdlog::set_pattern("stfx: %l: %v");
  if (!limit_kernels_from_environment()) return kExitBadInput;
  CLI::App app{"stfx - spatio-temporal video effects (S-TFX): cut the video volume along planes"};
  app.require_subcommand(1);
  app.set_version_flag("--version", kVersion);

  const std::vector<Command> commands = {add_info_command(app),   add_render_command(app),  add_planes_command(app),
                                         add_config_command(app), add_run_command(app),     add_backends_command(app),
                                         add_view_command(app),   add_preview_command(app), add_devices_command(app),
                                         add_segment_command(app)};

  // Generated from the definitions above (scripts/run.sh install writes them).
  if (argc == 2 && std::string(argv[1]) == "--man-page") {
    std::fputs(man_page(app, kVersion).c_str(), stdout);
    return kExitOk;
  }
  if (argc == 2 && std::string(argv[1]) == "--bash-completion") {
    std::fputs(bash_completion(app).c_str(), stdout);
    return kExitOk;
  }
  // An unknown first word is a misspelt command: say so, with the nearest.
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    names.reserve(commands.size());
    for (const Command& command : commands) names.push_back(command.app->get_name());
    const std::string word = argv[1];
    if (std::find(names.begin(), names.end(), word) == names.end()) {
      std::fprintf(stderr, "stfx: unknown command '%s'%s (commands: %s; see stfx --help)\n", escaped(word).c_str(),
                   nearest_hint(word, names).c_str(), join(names, ", ").c_str());
      return kExitBadInput;
    }
  }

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
