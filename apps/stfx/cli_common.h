// Shared pieces of the stfx subcommands. This is the CLI edge: the only place
// where Results become exit codes and one line on stderr.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "core/memory_budget.h"
#include "core/result.h"
#include "geometry/plane.h"
#include "io/format.h"
#include "io/load.h"
#include "segment/camera_motion.h"
#include "stv/clip.h"

namespace stfx::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitIo = 3;  // an output could not be written (full disk, permissions, read-only)
// Interrupted by a signal: 128 + the signal (130 SIGINT, 143 SIGTERM).

// Prints "stfx: MESSAGE" (control bytes escaped as \xNN: one line, whatever
// a bad file holds) and returns the exit code of the error's kind.
int report(const Error& error);
std::string escaped(const std::string& text);

Result<Size2> parse_size(const std::string& text, const std::string& option);
// 'ox,oy,ot;ux,uy,ut;vx,vy,vt'
Result<Plane> parse_plane_argument(const std::string& text, const std::string& option);
Result<InputFormat> parse_input_format(const std::string& text);
// --camera auto | fixed | moving (segment, render --object).
Result<CameraKind> parse_camera_kind(const std::string& text);

struct InputArguments {
  std::string format = "auto";
  std::string yuv;
  std::string memory_budget;
  bool no_autorotate = false;
};

// --codec h264|hevc|vp9|av1|prores|ffv1 and --crf N for video outputs.
void add_video_options(CLI::App& sub, std::string& codec, int& crf);

// Worker threads a command may be asked for (--threads; 0: every core).
inline constexpr int kMaxThreads = 256;
// --threads N on a subcommand: 0..kMaxThreads, checked by CLI11 (exit 2).
CLI::Option* add_threads_option(CLI::App& sub, int& threads, const std::string& help);
// The threads to use for --threads `requested` (0: every core).
int worker_threads(int requested);
// Warns once (spdlog) when the input is deeper than the 8 bits volumes hold.
void warn_if_reduced(const std::string& input, const StreamInfo& info);

Result<InputOptions> input_options(const InputArguments& args);
// --format, --yuv and --memory-budget, the same on every command that reads an input.
void add_input_options(CLI::App& sub, InputArguments& args);
Result<MemoryBudget> memory_budget(const InputArguments& args);

// What a command that loads a clip reads from its input options and
// --frames (empty: every frame), checked in that order.
struct ClipInput {
  InputOptions options;
  MemoryBudget budget{0};
  FrameRange range;
};
Result<ClipInput> clip_input(const InputArguments& args, const std::string& frames);

// A progress line on stderr: "\rrendering 12/101 [====    ]  11% 0:04, 3.0/s,
// ETA 0:30". Draws only when enabled; redraws at most every 1 %.
class Progress {
 public:
  Progress(std::string label, std::size_t total, bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void update(std::size_t done);
  // Ends the bar's line, so that what is printed next starts on its own.
  void done();

 private:
  std::string label_;
  std::size_t total_;
  bool enabled_;
  int last_percent_ = -1;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

// "1 frame", "2 frames".
std::string count_of(std::size_t count, const std::string& noun);

// BadInput when `output` would write over `input` (the same file, the same
// pattern, or a sequence into the input folder): refused even with --force,
// as the input would be lost.
Result<void> check_output_is_not_input(const std::string& input, const std::string& output);
// BadInput when two outputs of one command are the same file.
Result<void> check_distinct_outputs(const std::string& first, const std::string& second);

// The clip as one RGB volume (YUV and grey inputs converted), for views.
Result<Volume> rgb_volume(const Clip& clip, MemoryBudget& budget);

// --progress given, or stderr is a terminal.
bool progress_wanted(bool flag);

// load_clip() with a "loading" progress line when `show` (of `frames`, the
// frames the reader counts; 0 when it does not).
Result<Clip> load_clip_with_progress(FrameReader& reader, const std::string& name, const FrameRange& range,
                                     MemoryBudget& budget, std::size_t frames, bool show,
                                     VoxelOrder order = VoxelOrder::Rows);

}  // namespace stfx::cli
