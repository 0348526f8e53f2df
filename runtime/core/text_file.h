// Reading a small text file the user names (a plane file, a config): one
// clear line for every way it can fail, and never a wait on a FIFO or a
// device.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "core/result.h"

namespace stfx {

// Why `path` cannot be read as a file now, or "" when it can: "no such
// file", "cannot open: Too many levels of symbolic links", "is a folder",
// "is not a regular file (a FIFO, device or socket)", "cannot read:
// Permission denied". Never opens it, so a FIFO is never waited on. Every
// reader of a file the user names asks this first.
std::string file_problem(const std::string& path);

// The whole file, or BadInput "PATH: no such file" / "is a folder" / "is not a
// regular file (...)" / "cannot open: Too many levels of symbolic links" /
// "is larger than LIMIT for WHAT".
Result<std::string> read_text_file(const std::string& path, std::uint64_t limit, std::string_view what);

}  // namespace stfx
