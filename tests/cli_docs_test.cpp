// The man page, the bash completion and the install: generated from the CLI
// definitions, so every command and option of `stfx COMMAND --help` is in
// them; `cmake --install` (scripts/run.sh install) puts everything in place.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_support.h"

namespace stfx {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const char* const kCommands[] = {"info", "render", "planes", "config", "run", "backends", "view", "preview", "devices"};

TEST(CliDocs, TheManPageHasEveryCommandAndOption) {
  const auto man = test::run_stfx("--man-page");
  ASSERT_EQ(man.exit_code, 0) << man.output;
  EXPECT_THAT(man.output, ::testing::StartsWith(".TH STFX 1"));
  for (const char* command : kCommands) EXPECT_THAT(man.output, HasSubstr(".SS \"stfx " + std::string(command)));
  // Options as the commands define them (roff escapes '-').
  for (const char* option : {"\\-\\-no\\-autorotate", "\\-\\-save\\-planes", "\\-\\-memory\\-budget", "\\-\\-scene",
                             "\\-\\-threshold\\-min", "\\-\\-present"}) {
    EXPECT_THAT(man.output, HasSubstr(option)) << option;
  }
  EXPECT_THAT(man.output, HasSubstr(".SH EXIT STATUS"));
}

// Completion, as bash runs it: the words so far in COMP_WORDS.
std::string complete(const std::string& script, const std::string& words) {
  test::ScratchDir dir;
  const std::string file = dir.file("complete.sh");
  test::write_file(file, "source " + script + "\nCOMP_WORDS=(" + words +
                             ")\nCOMP_CWORD=$((${#COMP_WORDS[@]} - 1))\n_stfx\necho \"${COMPREPLY[*]}\"\n");
  return test::run_command("cd " + dir.path().string() + " && bash " + file).output;
}

TEST(CliDocs, BashCompletesCommandsAndEachCommandsOptions) {
  test::ScratchDir dir;
  const std::string script = dir.file("stfx.bash");
  ASSERT_EQ(test::run_command(std::string(STFX_CLI) + " --bash-completion > " + script).exit_code, 0);
  EXPECT_EQ(complete(script, "stfx re"), "render\n");
  EXPECT_THAT(complete(script, "stfx render --no-a"), HasSubstr("--no-autorotate"));
  EXPECT_THAT(complete(script, "stfx run --sc"), HasSubstr("--scene"));
  EXPECT_THAT(complete(script, "stfx run --sc"), ::testing::Not(HasSubstr("--save-planes")));
}

TEST(CliDocs, InstallPutsEverythingInPlace) {
  test::ScratchDir root;
  const auto installed = test::run_command("DESTDIR=" + root.path().string() + " " + std::string(STFX_CMAKE) +
                                           " --install " + std::string(STFX_BUILD_DIR) + " --prefix /opt/stfx");
  ASSERT_EQ(installed.exit_code, 0) << installed.output;
  const fs::path prefix = root.path() / "opt/stfx";
  for (const char* file : {"bin/stfx", "share/man/man1/stfx.1", "share/bash-completion/completions/stfx",
                           "lib/systemd/system/stfx.service", "share/stfx/pieces/liquid-time.toml",
                           "share/stfx/pieces/effects/standstill.plane", "share/doc/stfx/osc.md"}) {
    EXPECT_TRUE(fs::exists(prefix / file)) << file;
  }
  // The unit starts the binary where this prefix put it.
  EXPECT_THAT(test::read_file((prefix / "lib/systemd/system/stfx.service").string()),
              HasSubstr("ExecStart=/opt/stfx/bin/stfx run "));
  const auto version = test::run_command((prefix / "bin/stfx").string() + " --version");
  EXPECT_THAT(version.output, HasSubstr("stfx"));
}

}  // namespace
}  // namespace stfx
