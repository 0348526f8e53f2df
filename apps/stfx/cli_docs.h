// The man page (roff) and the bash completion script of stfx, generated from
// the CLI definitions: `stfx --man-page`, `stfx --bash-completion`.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace stfx::cli {

std::string man_page(const CLI::App& app, const std::string& version);
std::string bash_completion(const CLI::App& app);

}  // namespace stfx::cli
