// Internal: small binary file helpers shared by the headerless and simple
// formats (y4m, planar/separated YUV, raw volumes). Every error names the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "core/result.h"
#include "io/format.h"
#include "stv/frame.h"

namespace stfx::io {

// A file opened for reading at explicit offsets (pread), so readers keep their
// own position and never need a per-frame buffer.
class InputFile {
 public:
  // Fails with BadInput "PATH: no such file", "PATH: is a folder", ...
  static Result<InputFile> open(const std::string& path);

  InputFile() = default;
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  InputFile(InputFile&& other) noexcept;
  InputFile& operator=(InputFile&& other) noexcept;
  ~InputFile();

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::uint64_t size() const { return size_; }  // at open
  // Reads up to `count` bytes at `offset`; fewer only at the end of the file.
  Result<std::size_t> read_at(std::uint64_t offset, void* data, std::size_t count) const;
  // Reads exactly `count` bytes or fails with BadInput "PATH: WHAT: truncated ...".
  Result<void> read_exact(std::uint64_t offset, void* data, std::size_t count, const std::string& what) const;

 private:
  int fd_ = -1;
  std::string path_;
  std::uint64_t size_ = 0;
};

// A file written sequentially under a temporary name; errors name the final path.
class OutputFile {
 public:
  static Result<OutputFile> create(const std::string& temp_path, const std::string& final_path);

  OutputFile() = default;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  OutputFile(OutputFile&& other) noexcept;
  OutputFile& operator=(OutputFile&& other) noexcept;
  ~OutputFile();

  [[nodiscard]] bool is_open() const { return file_ != nullptr; }
  Result<void> write(const void* data, std::size_t count);
  Result<void> write(std::string_view text) { return write(text.data(), text.size()); }
  // Flushes and closes, reporting any deferred write error.
  Result<void> close();

 private:
  std::FILE* file_ = nullptr;
  std::string final_path_;
};

// Makes untrusted text safe to quote in a one-line message: non-printable
// bytes become '?', and long text is cut to `limit` characters plus "...".
std::string printable(std::string_view text, std::size_t limit = 40);

// A non-negative decimal integer made of digits only (no sign, no spaces);
// nullopt when malformed or above INT64_MAX.
std::optional<std::int64_t> parse_count(std::string_view text);
// A finite decimal number (strtod syntax without leading/trailing junk).
std::optional<double> parse_number(std::string_view text);

// Reads the planes of `frame` (allocated to `format` here: buffers are reused)
// from `file` at `offset`, back to back. `what` names the frame in errors.
Result<void> read_frame_planes(const InputFile& file, std::uint64_t offset, const FrameFormat& format, Frame& frame,
                               const std::string& what);
// A reader of headerless files holding frames of `info.format` back to back,
// planes in order (raw volumes, planar YUV). `info.frame_count` must be set:
// the opener has checked the file holds exactly that many frames.
std::unique_ptr<FrameReader> make_contiguous_frame_reader(InputFile file, StreamInfo info);

// Fails with Internal "PATH: ..." when `frame` does not have `format` or its
// planes are not sized for it (a caller's bug, never a user's).
Result<void> check_frame(const std::string& path, const Frame& frame, const FrameFormat& format);
// Writes every plane of `frame` (checked against `format`).
Result<void> write_frame_planes(OutputFile& file, const std::string& path, const Frame& frame,
                                const FrameFormat& format);
// Bytes of one frame of `format`, computed with overflow checks (nullopt on
// overflow or an empty size).
std::optional<std::uint64_t> checked_frame_bytes(const FrameFormat& format);
// "176x144 YUV 4:2:0", "33x17 grey".
std::string describe_format(const FrameFormat& format);

}  // namespace stfx::io
