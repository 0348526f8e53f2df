#include "io/binary_file.h"

#include "core/checked.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <utility>

namespace stfx::io {

namespace {

std::string errno_text(int error) {
  return std::strerror(error);
}

}  // namespace

Result<InputFile> InputFile::open(const std::string& path) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer (it is refused
  // below as not a regular file); it changes nothing for regular files.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    const int error = errno;
    if (error == ENOENT) return bad_input(path + ": no such file");
    if (error == EACCES || error == EISDIR || error == ENOTDIR || error == ELOOP || error == ENAMETOOLONG) {
      return bad_input(path + ": cannot open: " + errno_text(error));
    }
    return internal_error(path + ": cannot open: " + errno_text(error));
  }
  struct stat info {};
  if (::fstat(fd, &info) != 0) {
    const int error = errno;
    ::close(fd);
    return internal_error(path + ": cannot read its size: " + errno_text(error));
  }
  if (S_ISDIR(info.st_mode)) {
    ::close(fd);
    return bad_input(path + ": is a folder, not a file");
  }
  if (!S_ISREG(info.st_mode)) {
    ::close(fd);
    return bad_input(path + ": is not a regular file (a FIFO, device or socket cannot be read as frames)");
  }
  InputFile file;
  file.fd_ = fd;
  file.path_ = path;
  file.size_ = static_cast<std::uint64_t>(info.st_size);
  return file;
}

InputFile::InputFile(InputFile&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), path_(std::move(other.path_)), size_(other.size_) {}

InputFile& InputFile::operator=(InputFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
    size_ = other.size_;
  }
  return *this;
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

Result<std::size_t> InputFile::read_at(std::uint64_t offset, void* data, std::size_t count) const {
  if (fd_ < 0) return internal_error(path_ + ": read from a closed file");
  auto* out = static_cast<unsigned char*>(data);
  std::size_t done = 0;
  while (done < count) {
    const std::uint64_t at = offset + done;
    if (at > static_cast<std::uint64_t>(INT64_MAX)) break;
    const ssize_t got = ::pread(fd_, out + done, count - done, static_cast<off_t>(at));
    if (got < 0) {
      if (errno == EINTR) continue;
      return internal_error(path_ + ": read failed: " + errno_text(errno));
    }
    if (got == 0) break;
    done += static_cast<std::size_t>(got);
  }
  return done;
}

Result<void> InputFile::read_exact(std::uint64_t offset, void* data, std::size_t count, const std::string& what) const {
  auto got = read_at(offset, data, count);
  if (!got) return got.error();
  if (*got != count) {
    return bad_input(path_ + ": " + what + ": truncated (" + std::to_string(*got) + " of " + std::to_string(count) +
                     " bytes; the file may have changed since it was opened)");
  }
  return {};
}

Result<OutputFile> OutputFile::create(const std::string& temp_path, const std::string& final_path) {
  std::FILE* file = std::fopen(temp_path.c_str(), "wb");
  if (file == nullptr) {
    const int error = errno;
    // A missing folder is the argument's fault; the rest is the system's
    // (permissions, a read-only or full filesystem): one kind per problem,
    // whatever the format.
    if (error == ENOENT || error == ENOTDIR) return bad_input(final_path + ": cannot create: " + errno_text(error));
    return io_error(final_path + ": cannot create: " + errno_text(error));
  }
  OutputFile out;
  out.file_ = file;
  out.final_path_ = final_path;
  return out;
}

OutputFile::OutputFile(OutputFile&& other) noexcept
    : file_(std::exchange(other.file_, nullptr)), final_path_(std::move(other.final_path_)) {}

OutputFile& OutputFile::operator=(OutputFile&& other) noexcept {
  if (this != &other) {
    if (file_ != nullptr) std::fclose(file_);
    file_ = std::exchange(other.file_, nullptr);
    final_path_ = std::move(other.final_path_);
  }
  return *this;
}

OutputFile::~OutputFile() {
  if (file_ != nullptr) std::fclose(file_);
}

Result<void> OutputFile::write(const void* data, std::size_t count) {
  if (file_ == nullptr) return internal_error(final_path_ + ": write to a closed file");
  if (count == 0) return {};
  if (std::fwrite(data, 1, count, file_) != count) {
    return io_error(final_path_ + ": write failed: " + errno_text(errno));
  }
  return {};
}

Result<void> OutputFile::close() {
  if (file_ == nullptr) return {};
  std::FILE* file = std::exchange(file_, nullptr);
  const bool flushed = std::fflush(file) == 0 && std::ferror(file) == 0;
  const int error = errno;
  const bool closed = std::fclose(file) == 0;
  if (!flushed || !closed) return io_error(final_path_ + ": write failed: " + errno_text(error));
  return {};
}

std::string printable(std::string_view text, std::size_t limit) {
  std::string out;
  for (const char c : text.substr(0, limit)) {
    const auto byte = static_cast<unsigned char>(c);
    out += (byte >= 0x20 && byte < 0x7f) ? c : '?';
  }
  if (text.size() > limit) out += "...";
  return out;
}

std::optional<std::int64_t> parse_count(std::string_view text) {
  if (text.empty()) return std::nullopt;
  for (const char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
  }
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size()) return std::nullopt;
  return value;
}

std::optional<double> parse_number(std::string_view text) {
  if (text.empty()) return std::nullopt;
  const char* begin = text.data();
  if (*begin == '+') ++begin;  // from_chars refuses a leading '+'
  double value = 0;
  const auto [end, error] = std::from_chars(begin, text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

Result<void> check_frame(const std::string& path, const Frame& frame, const FrameFormat& format) {
  if (frame.format != format) {
    return internal_error(path + ": given a " + describe_format(frame.format) + " frame, expected " +
                          describe_format(format));
  }
  for (int i = 0; i < format.plane_count(); ++i) {
    const Image& plane = frame.planes[static_cast<std::size_t>(i)];
    if (plane.layout != format.plane(i) || plane.pixels.size() < plane.layout.bytes()) {
      return internal_error(path + ": frame plane " + std::to_string(i) + " is not sized for " +
                            describe_format(format));
    }
  }
  return {};
}

namespace {

class ContiguousFrameReader final : public FrameReader {
 public:
  ContiguousFrameReader(InputFile file, StreamInfo info)
      : file_(std::move(file)), info_(std::move(info)), frame_bytes_(info_.format.frame_bytes()) {}

  [[nodiscard]] const StreamInfo& info() const override { return info_; }

  Result<bool> read(Frame& frame) override {
    if (next_ >= *info_.frame_count) return false;
    const std::uint64_t offset = static_cast<std::uint64_t>(next_) * frame_bytes_;  // <= file size
    STFX_TRY(read_frame_planes(file_, offset, info_.format, frame, "frame " + std::to_string(next_)));
    ++next_;
    return true;
  }

  Result<void> skip(std::size_t count) override {
    next_ += std::min(count, *info_.frame_count - next_);
    return {};
  }

 private:
  InputFile file_;
  StreamInfo info_;
  std::uint64_t frame_bytes_;
  std::size_t next_ = 0;
};

}  // namespace

std::unique_ptr<FrameReader> make_contiguous_frame_reader(InputFile file, StreamInfo info) {
  return std::make_unique<ContiguousFrameReader>(std::move(file), std::move(info));
}

Result<void> read_frame_planes(const InputFile& file, std::uint64_t offset, const FrameFormat& format, Frame& frame,
                               const std::string& what) {
  frame.allocate(format);
  for (int i = 0; i < format.plane_count(); ++i) {
    Image& plane = frame.planes[static_cast<std::size_t>(i)];
    const std::size_t bytes = plane.layout.bytes();
    STFX_TRY(file.read_exact(offset, plane.pixels.data(), bytes, what));
    offset += bytes;
  }
  return {};
}

Result<void> write_frame_planes(OutputFile& file, const std::string& path, const Frame& frame,
                                const FrameFormat& format) {
  STFX_TRY(check_frame(path, frame, format));
  for (int i = 0; i < format.plane_count(); ++i) {
    const Image& plane = frame.planes[static_cast<std::size_t>(i)];
    STFX_TRY(file.write(plane.pixels.data(), plane.layout.bytes()));
  }
  return {};
}

std::optional<std::uint64_t> checked_frame_bytes(const FrameFormat& format) {
  if (format.width <= 0 || format.height <= 0) return std::nullopt;
  std::optional<std::uint64_t> total = 0;
  for (int i = 0; i < format.plane_count() && total; ++i) {
    const PlaneLayout plane = format.plane(i);
    const auto bytes =
        checked_product(static_cast<std::uint64_t>(plane.width), static_cast<std::uint64_t>(plane.height),
                        static_cast<std::uint64_t>(plane.channels));
    total = bytes ? checked_add(*total, *bytes) : std::nullopt;
  }
  return total;
}

std::string describe_format(const FrameFormat& format) {
  return std::to_string(format.width) + "x" + std::to_string(format.height) + " " + to_string(format.model);
}

}  // namespace stfx::io
