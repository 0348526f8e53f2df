// Helpers shared by the tests: a scratch folder, running the CLI, synthetic volumes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace stfx::test {

// A fresh folder under the system temp dir, removed with its contents at the end.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }
  // Names of everything in the folder, sorted.
  [[nodiscard]] std::vector<std::string> entries() const;

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs a shell command line, capturing its output.
CommandResult run_command(const std::string& command_line);
// Runs build/bin/stfx with the given arguments (already shell-quoted as needed).
CommandResult run_stfx(const std::string& arguments);
// The "frame N HASH" lines of `stfx run --hash` output, by frame index.
std::map<int, std::string> frame_hashes(const std::string& output);

std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& contents);

// Path of a file in the repository.
std::string source_path(const std::string& relative);

}  // namespace stfx::test
