// file:PATH — replays any file open_reader() reads (image sequences, video,
// .y4m, .qcif/.yuv, separated .y/.u/.v, .raw+.rawid) as RGB frames.
//
//   loop=0|1                      at the end, start again (timestamps go on)
//   fps=F                         timestamps at F per second (0.1..1000), else the file's rate
//   format=auto|qcif|yuv420|y4m|raw   like --format
//   yuv=WxH                       frame size of headerless YUV (like --yuv)
//   size=WxH                      scale to this size (bilinear)
//
// Ownership: open_file_source() transfers the source to the caller.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "core/result.h"
#include "io/format.h"
#include "source_spec.h"

namespace stfx::capture {

struct FileSourceOptions {
  std::string path;
  bool loop = false;
  std::optional<double> fps;  // forced rate
  InputOptions input;         // format= and yuv=
  std::optional<Size2> size;  // size=
};

// Checks every parameter of a file: spec (used by parse_source_spec too).
Result<FileSourceOptions> file_source_options(const SourceSpec& spec);

Result<std::unique_ptr<FrameSource>> open_file_source(const SourceSpec& spec, const SourceOpenOptions& options);

}  // namespace stfx::capture
