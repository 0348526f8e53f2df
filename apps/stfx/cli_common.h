// Shared pieces of the stfx subcommands. This is the CLI edge: the only place
// where Results become exit codes and one line on stderr.
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "core/memory_budget.h"
#include "core/result.h"
#include "geometry/plane.h"
#include "io/format.h"
#include "stv/clip.h"

namespace stfx::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;

// Prints "stfx: MESSAGE" and returns the exit code of the error's kind.
int report(const Error& error);

Result<Size2> parse_size(const std::string& text, const std::string& option);
// 'ox,oy,ot;ux,uy,ut;vx,vy,vt'
Result<Plane> parse_plane_argument(const std::string& text, const std::string& option);
Result<InputFormat> parse_input_format(const std::string& text);

struct InputArguments {
  std::string format = "auto";
  std::string yuv;
  std::string memory_budget;
};

Result<InputOptions> input_options(const InputArguments& args);
// --format, --yuv and --memory-budget, the same on every command that reads an input.
void add_input_options(CLI::App& sub, InputArguments& args);
Result<MemoryBudget> memory_budget(const InputArguments& args);

// A progress line on stderr: "\rrendering 12/101 [=====     ]". Draws only
// when enabled; redraws at most every 1 %.
class Progress {
 public:
  Progress(std::string label, std::size_t total, bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void update(std::size_t done);

 private:
  std::string label_;
  std::size_t total_;
  bool enabled_;
  int last_percent_ = -1;
  bool drawn_ = false;
};

// The clip as one RGB volume (YUV and grey inputs converted), for views.
Result<Volume> rgb_volume(const Clip& clip, MemoryBudget& budget);

// --progress given, or stderr is a terminal.
bool progress_wanted(bool flag);

}  // namespace stfx::cli
