// YUV4MPEG2 (.y4m): a text header line, then per frame a "FRAME" line and the
// planes. stfx reads and writes 8-bit 4:2:0 and mono.
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <string_view>
#include <vector>

#include "core/atomic_output.h"
#include "core/checked.h"
#include "io/binary_file.h"
#include "io/readers_writers.h"

namespace stfx::io {

namespace {

constexpr std::string_view kMagic = "YUV4MPEG2";
constexpr std::size_t kMaxHeaderLine = 4096;   // stream header, parameters included
constexpr std::size_t kMaxFrameHeader = 1024;  // "FRAME" line, parameters included

// Finds the '\n' ending the line at `offset`, reading at most `limit` bytes.
// Returns the line without its '\n' in `line`, or nullopt when none is found.
Result<std::optional<std::string_view>> read_line(const InputFile& file, std::uint64_t offset,
                                                  std::array<char, kMaxHeaderLine>& buffer, std::size_t limit) {
  auto got = file.read_at(offset, buffer.data(), limit);
  if (!got) return got.error();
  const std::string_view data(buffer.data(), *got);
  const std::size_t end = data.find('\n');
  if (end == std::string_view::npos) return std::optional<std::string_view>{};
  return std::optional<std::string_view>{data.substr(0, end)};
}

Result<int> parse_dimension(const std::string& path, std::string_view token, const char* name) {
  const auto value = parse_count(token.substr(1));
  if (!value) return bad_input(path + ": bad " + name + " '" + printable(token) + "' in the YUV4MPEG2 header");
  if (*value <= 0 || *value > kMaxDimension) {
    return bad_input(path + ": " + name + " " + printable(token.substr(1)) + " is outside 1.." +
                     std::to_string(kMaxDimension));
  }
  return static_cast<int>(*value);
}

// "F30000:1001" -> 29.97; "F0:0" (unknown) -> 25.
Result<double> parse_rate(const std::string& path, std::string_view token) {
  const std::string_view value = token.substr(1);
  const std::size_t colon = value.find(':');
  const auto num = colon == std::string_view::npos ? std::nullopt : parse_count(value.substr(0, colon));
  const auto den = colon == std::string_view::npos ? std::nullopt : parse_count(value.substr(colon + 1));
  if (!num || !den) {
    return bad_input(path + ": bad frame rate '" + printable(token) + "' (expected F<num>:<den>, e.g. F25:1)");
  }
  if (*num == 0 && *den == 0) return 25.0;
  if (*num == 0 || *den == 0) return bad_input(path + ": frame rate '" + printable(token) + "' is not positive");
  return static_cast<double>(*num) / static_cast<double>(*den);
}

Result<ColourModel> parse_colour(const std::string& path, std::string_view token) {
  const std::string_view tag = token.substr(1);
  if (tag == "420" || tag == "420jpeg" || tag == "420paldv" || tag == "420mpeg2") return ColourModel::Yuv420;
  if (tag == "mono") return ColourModel::Grey;
  return bad_input(path + ": colour space " + printable(token) + " is not supported; stfx reads 4:2:0 and mono");
}

struct Header {
  FrameFormat format;
  double fps = 25.0;
  std::uint64_t length = 0;  // bytes, '\n' included
};

Result<Header> parse_header(const InputFile& file, std::array<char, kMaxHeaderLine>& buffer) {
  const std::string& path = file.path();
  if (file.size() == 0) return bad_input(path + ": empty file (not a YUV4MPEG2 stream)");
  auto line = read_line(file, 0, buffer, buffer.size());
  if (!line) return line.error();
  const std::string_view prefix(buffer.data(), std::min<std::size_t>(kMagic.size() + 1, file.size()));
  const bool magic_ok =
      prefix.substr(0, kMagic.size()) == kMagic &&
      (prefix.size() == kMagic.size() || prefix[kMagic.size()] == ' ' || prefix[kMagic.size()] == '\n');
  if (!magic_ok) return bad_input(path + ": not a YUV4MPEG2 file (it does not start with 'YUV4MPEG2 ')");
  if (!*line) {
    return bad_input(path + ": the YUV4MPEG2 header line is not terminated by a newline within " +
                     std::to_string(kMaxHeaderLine) + " bytes");
  }
  Header header;
  header.length = (*line)->size() + 1;
  header.format.model = ColourModel::Yuv420;  // no C tag means 420jpeg
  std::string_view rest = (*line)->substr(kMagic.size());
  while (!rest.empty()) {
    const std::size_t space = rest.find(' ');
    const std::string_view token = rest.substr(0, space);
    rest = space == std::string_view::npos ? std::string_view{} : rest.substr(space + 1);
    if (token.empty()) continue;
    switch (token[0]) {
      case 'W': {
        auto value = parse_dimension(path, token, "width");
        if (!value) return value.error();
        header.format.width = *value;
        break;
      }
      case 'H': {
        auto value = parse_dimension(path, token, "height");
        if (!value) return value.error();
        header.format.height = *value;
        break;
      }
      case 'F': {
        auto value = parse_rate(path, token);
        if (!value) return value.error();
        header.fps = *value;
        break;
      }
      case 'C': {
        auto value = parse_colour(path, token);
        if (!value) return value.error();
        header.format.model = *value;
        break;
      }
      default:
        break;  // I (interlacing), A (aspect), X (extensions): not needed
    }
  }
  if (header.format.width == 0) return bad_input(path + ": the YUV4MPEG2 header has no width (W)");
  if (header.format.height == 0) return bad_input(path + ": the YUV4MPEG2 header has no height (H)");
  STFX_TRY(validate_frame_size(path, header.format.width, header.format.height));
  return header;
}

class Y4mReader final : public FrameReader {
 public:
  Y4mReader(InputFile file, StreamInfo info, std::vector<std::uint64_t> offsets)
      : file_(std::move(file)), info_(std::move(info)), offsets_(std::move(offsets)) {}

  [[nodiscard]] const StreamInfo& info() const override { return info_; }

  Result<bool> read(Frame& frame) override {
    if (next_ >= offsets_.size()) return false;
    STFX_TRY(read_frame_planes(file_, offsets_[next_], info_.format, frame, "frame " + std::to_string(next_)));
    ++next_;
    return true;
  }

  Result<void> skip(std::size_t count) override {
    next_ += std::min(count, offsets_.size() - next_);
    return {};
  }

 private:
  InputFile file_;
  StreamInfo info_;
  std::vector<std::uint64_t> offsets_;  // of each frame's pixels
  std::size_t next_ = 0;
};

// Checks every frame header and records where each frame's pixels start, so
// the count is exact and a damaged file fails at open.
Result<std::vector<std::uint64_t>> scan_frames(const InputFile& file, std::uint64_t start, std::uint64_t frame_bytes,
                                               std::array<char, kMaxHeaderLine>& buffer) {
  const std::string& path = file.path();
  std::vector<std::uint64_t> offsets;
  std::uint64_t at = start;
  while (at < file.size()) {
    const std::string where = path + ": frame " + std::to_string(offsets.size()) + ": ";
    auto line = read_line(file, at, buffer, kMaxFrameHeader);
    if (!line) return line.error();
    const std::string_view head(buffer.data(), std::min<std::uint64_t>(file.size() - at, 5));
    const bool is_frame = head == "FRAME" && (!*line || (*line)->size() == 5 || (**line)[5] == ' ');
    if (!is_frame) {
      return bad_input(where + "expected a FRAME header at byte " + std::to_string(at) + ", found '" + printable(head) +
                       "'");
    }
    if (!*line) {
      if (file.size() - at < kMaxFrameHeader) return bad_input(where + "truncated FRAME header");
      return bad_input(where + "the FRAME header has no end within " + std::to_string(kMaxFrameHeader) + " bytes");
    }
    const std::uint64_t pixels = at + (*line)->size() + 1;
    const auto end = checked_add(pixels, frame_bytes);
    if (!end || *end > file.size()) {
      return bad_input(where + "truncated: " + std::to_string(file.size() - pixels) + " of " +
                       std::to_string(frame_bytes) + " bytes");
    }
    offsets.push_back(pixels);
    at = *end;
  }
  if (offsets.empty()) return bad_input(path + ": no frames after the YUV4MPEG2 header");
  return offsets;
}

// Frame rate as the smallest exact rational; NTSC rates as N*1000:1001.
Result<std::string> rate_text(const std::string& path, double fps) {
  if (!std::isfinite(fps) || fps <= 0 || fps > 1e6) {
    return bad_input(path + ": frame rate " + std::to_string(fps) + " is outside (0, 1000000]");
  }
  const double whole = std::round(fps);
  if (std::abs(fps - whole) < 1e-9 * fps) return std::to_string(static_cast<std::int64_t>(whole)) + ":1";
  const double ntsc = std::round(fps * 1.001);
  if (ntsc >= 1 && std::abs(fps - ntsc * 1000.0 / 1001.0) < 1e-3) {
    return std::to_string(static_cast<std::int64_t>(ntsc) * 1000) + ":1001";
  }
  for (std::int64_t den = 2; den <= 1000; ++den) {
    const double num = std::round(fps * static_cast<double>(den));
    if (std::abs(fps - num / static_cast<double>(den)) < 1e-9 * fps) {
      return std::to_string(static_cast<std::int64_t>(num)) + ":" + std::to_string(den);
    }
  }
  auto num = static_cast<std::int64_t>(std::round(fps * 1000000.0));
  std::int64_t den = 1000000;
  const std::int64_t divisor = std::gcd(num, den);
  num /= divisor;
  den /= divisor;
  return std::to_string(num) + ":" + std::to_string(den);
}

class Y4mWriter final : public FrameWriter {
 public:
  Y4mWriter(std::string path, FrameFormat format, AtomicOutputs outputs, OutputFile file)
      : path_(std::move(path)), format_(format), outputs_(std::move(outputs)), file_(std::move(file)) {}

  [[nodiscard]] const FrameFormat& format() const override { return format_; }

  Result<void> write(const Frame& frame) override {
    if (!file_.is_open()) return internal_error(path_ + ": write after finish");
    STFX_TRY(check_frame(path_, frame, format_));
    STFX_TRY(file_.write(std::string_view("FRAME\n")));
    return write_frame_planes(file_, path_, frame, format_);
  }

  Result<void> finish() override {
    STFX_TRY(file_.close());
    return outputs_.commit();
  }

 private:
  std::string path_;
  FrameFormat format_;
  AtomicOutputs outputs_;
  OutputFile file_;
};

}  // namespace

Result<std::unique_ptr<FrameReader>> open_y4m_reader(const std::string& path) {
  auto file = InputFile::open(path);
  if (!file) return file.error();
  std::array<char, kMaxHeaderLine> buffer{};
  auto header = parse_header(*file, buffer);
  if (!header) return header.error();
  const FrameFormat& format = header->format;
  const auto frame_bytes = checked_frame_bytes(format);
  if (!frame_bytes) return bad_input(path + ": frame size " + describe_format(format) + " overflows");
  auto offsets = scan_frames(*file, header->length, *frame_bytes, buffer);
  if (!offsets) return offsets.error();
  StreamInfo info;
  info.format = format;
  info.fps = header->fps;
  info.frame_count = offsets->size();
  info.description = format.model == ColourModel::Yuv420 ? "YUV4MPEG2 4:2:0" : "YUV4MPEG2 mono";
  return std::unique_ptr<FrameReader>(
      std::make_unique<Y4mReader>(std::move(*file), std::move(info), std::move(*offsets)));
}

Result<std::unique_ptr<FrameWriter>> open_y4m_writer(const std::string& path, const FrameFormat& format,
                                                     const OutputOptions& options) {
  if (format.model != ColourModel::Yuv420 && format.model != ColourModel::Grey) {
    return bad_input(path + ": YUV4MPEG2 output takes YUV 4:2:0 or grey frames, not " + to_string(format.model));
  }
  STFX_TRY(validate_frame_size(path, format.width, format.height));
  auto rate = rate_text(path, options.fps);
  if (!rate) return rate.error();
  STFX_TRY(check_may_write(path, options.force));
  AtomicOutputs outputs;
  auto file = OutputFile::create(outputs.add(path), path);
  if (!file) return file.error();
  const std::string header = std::string(kMagic) + " W" + std::to_string(format.width) + " H" +
                             std::to_string(format.height) + " F" + *rate + " Ip A1:1 " +
                             (format.model == ColourModel::Yuv420 ? "C420jpeg" : "Cmono") + "\n";
  STFX_TRY(file->write(header));
  return std::unique_ptr<FrameWriter>(std::make_unique<Y4mWriter>(path, format, std::move(outputs), std::move(*file)));
}

}  // namespace stfx::io
