// YUV4MPEG2 (.y4m): a text header line, then per frame a "FRAME" line and the
// planes. stfx writes 8-bit 4:2:0 in limited range (untagged: the
// format's default) and mono; it reads 8-bit 4:2:0, mono, and 4:2:2 / 4:4:4 (chroma averaged to
// 4:2:0), full range (XCOLORRANGE=FULL) converted to limited. Deeper samples
// (C420p10, ...) are refused with "8-bit only".
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <optional>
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

// The C tag: the sampling of the stored chroma. 4:2:2 and 4:4:4 are read as
// stfx's 4:2:0 (chroma averaged); deeper samples are refused for now.
enum class Chroma { C420, C422, C444, Mono };

Result<Chroma> parse_colour(const std::string& path, std::string_view token) {
  const std::string_view tag = token.substr(1);
  if (tag == "420" || tag == "420jpeg" || tag == "420paldv" || tag == "420mpeg2") return Chroma::C420;
  if (tag == "422") return Chroma::C422;
  if (tag == "444") return Chroma::C444;
  if (tag == "mono") return Chroma::Mono;
  if (tag.find('p') != std::string_view::npos || tag == "mono16" || tag.substr(0, 4) == "mono") {
    return bad_input(path + ": colour space " + printable(token) +
                     " has more than 8 bits per sample; stfx reads 8-bit only for now (convert with ffmpeg -pix_fmt "
                     "yuv420p)");
  }
  return bad_input(path + ": colour space " + printable(token) +
                   " is not supported; stfx reads 8-bit 4:2:0, 4:2:2, 4:4:4 and mono");
}

// XCOLORRANGE=FULL (ffmpeg writes it for yuvj sources) or LIMITED.
Result<bool> parse_range(const std::string& path, std::string_view token) {
  const std::string_view value = token.substr(std::string_view("XCOLORRANGE=").size());
  if (value == "FULL") return true;
  if (value == "LIMITED") return false;
  return bad_input(path + ": bad " + printable(token) + " in the YUV4MPEG2 header (expected FULL or LIMITED)");
}

struct Header {
  FrameFormat format;
  Chroma chroma = Chroma::C420;  // no C tag means 420jpeg
  bool full_range = false;
  bool rate_unknown = false;  // F0:0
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
        header.rate_unknown = token == "F0:0";
        break;
      }
      case 'C': {
        auto value = parse_colour(path, token);
        if (!value) return value.error();
        header.chroma = *value;
        header.format.model = *value == Chroma::Mono ? ColourModel::Grey : ColourModel::Yuv420;
        break;
      }
      case 'X':
        if (token.substr(0, 12) == "XCOLORRANGE=") {
          auto full = parse_range(path, token);
          if (!full) return full.error();
          header.full_range = *full;
        }
        break;  // other extensions: not needed
      default:
        break;  // I (interlacing), A (aspect): not needed
    }
  }
  if (header.format.width == 0) return bad_input(path + ": the YUV4MPEG2 header has no width (W)");
  if (header.format.height == 0) return bad_input(path + ": the YUV4MPEG2 header has no height (H)");
  STFX_TRY(validate_frame_size(path, header.format.width, header.format.height));
  return header;
}

// The stored planes of one frame: Y, then U and V at the C tag's sampling.
FrameFormat stored_chroma_size(const Header& header, int& chroma_width, int& chroma_height) {
  const int w = header.format.width;
  const int h = header.format.height;
  chroma_width = header.chroma == Chroma::C444 ? w : (w + 1) / 2;
  chroma_height = header.chroma == Chroma::C420 ? (h + 1) / 2 : h;
  return header.format;
}

std::optional<std::uint64_t> stored_frame_bytes(const Header& header) {
  if (header.chroma == Chroma::Mono || header.chroma == Chroma::C420) return checked_frame_bytes(header.format);
  int cw = 0;
  int ch = 0;
  stored_chroma_size(header, cw, ch);
  const auto luma =
      checked_mul(static_cast<std::uint64_t>(header.format.width), static_cast<std::uint64_t>(header.format.height));
  const auto chroma = checked_mul(static_cast<std::uint64_t>(cw), static_cast<std::uint64_t>(ch));
  if (!luma || !chroma) return std::nullopt;
  const auto both = checked_mul(*chroma, std::uint64_t{2});
  if (!both) return std::nullopt;
  return checked_add(*luma, *both);
}

// Full-range samples to stfx's limited range (its YUV convention, colour.h):
// Y 0..255 -> 16..235, U/V 0..255 -> 16..240 around 128.
struct RangeTables {
  std::array<std::uint8_t, 256> luma{};
  std::array<std::uint8_t, 256> chroma{};
  RangeTables() {
    for (int v = 0; v < 256; ++v) {
      luma[static_cast<std::size_t>(v)] = static_cast<std::uint8_t>(std::lround(16.0 + v * 219.0 / 255.0));
      chroma[static_cast<std::size_t>(v)] =
          static_cast<std::uint8_t>(std::clamp(std::lround(128.0 + (v - 128) * 224.0 / 255.0), 16L, 240L));
    }
  }
};

class Y4mReader final : public FrameReader {
 public:
  Y4mReader(InputFile file, StreamInfo info, std::vector<std::uint64_t> offsets, const Header& header)
      : file_(std::move(file)),
        info_(std::move(info)),
        offsets_(std::move(offsets)),
        chroma_(header.chroma),
        full_range_(header.full_range) {
    if (chroma_ == Chroma::C422 || chroma_ == Chroma::C444) {
      stored_chroma_size(header, chroma_width_, chroma_height_);
      stored_.resize(static_cast<std::size_t>(chroma_width_) * static_cast<std::size_t>(chroma_height_));
    }
  }

  [[nodiscard]] const StreamInfo& info() const override { return info_; }

  Result<bool> read(Frame& frame) override {
    if (next_ >= offsets_.size()) return false;
    const std::string what = "frame " + std::to_string(next_);
    if (chroma_ == Chroma::C420 || chroma_ == Chroma::Mono) {
      STFX_TRY(read_frame_planes(file_, offsets_[next_], info_.format, frame, what));
    } else {
      STFX_TRY(read_subsampled(frame, what));
    }
    if (full_range_) to_limited_range(frame);
    ++next_;
    return true;
  }

  Result<void> skip(std::size_t count) override {
    next_ += std::min(count, offsets_.size() - next_);
    return {};
  }

 private:
  // Y as stored; each chroma plane read into stored_ and averaged down to 4:2:0.
  Result<void> read_subsampled(Frame& frame, const std::string& what) {
    frame.allocate(info_.format);
    std::uint64_t at = offsets_[next_];
    Image& luma = frame.planes[0];
    STFX_TRY(file_.read_exact(at, luma.pixels.data(), luma.layout.bytes(), what));
    at += luma.layout.bytes();
    const int step_x = chroma_ == Chroma::C444 ? 2 : 1;
    for (std::size_t p = 1; p <= 2; ++p) {
      STFX_TRY(file_.read_exact(at, stored_.data(), stored_.size(), what));
      at += stored_.size();
      Image& plane = frame.planes[p];
      for (int y = 0; y < plane.layout.height; ++y) {
        const std::uint8_t* r0 = stored_.data() + static_cast<std::size_t>(2 * y) * chroma_width_;
        const std::uint8_t* r1 =
            stored_.data() + static_cast<std::size_t>(std::min(2 * y + 1, chroma_height_ - 1)) * chroma_width_;
        std::uint8_t* out = plane.row(y);
        for (int x = 0; x < plane.layout.width; ++x) {
          const int x0 = x * step_x;
          const int x1 = std::min(x0 + step_x - 1, chroma_width_ - 1);
          const int sum = r0[x0] + r0[x1] + r1[x0] + r1[x1];
          out[x] = static_cast<std::uint8_t>((sum + 2) / 4);
        }
      }
    }
    return {};
  }

  void to_limited_range(Frame& frame) const {
    static const RangeTables tables;
    for (int p = 0; p < frame.format.plane_count(); ++p) {
      const auto& table = p == 0 ? tables.luma : tables.chroma;
      for (std::uint8_t& v : frame.planes[static_cast<std::size_t>(p)].pixels) v = table[v];
    }
  }

  InputFile file_;
  StreamInfo info_;
  std::vector<std::uint64_t> offsets_;  // of each frame's pixels
  Chroma chroma_;
  bool full_range_;
  int chroma_width_ = 0;  // stored chroma planes (4:2:2, 4:4:4)
  int chroma_height_ = 0;
  std::vector<std::uint8_t> stored_;  // one stored chroma plane, reused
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
  const auto frame_bytes = stored_frame_bytes(*header);
  if (!frame_bytes) return bad_input(path + ": frame size " + describe_format(format) + " overflows");
  auto offsets = scan_frames(*file, header->length, *frame_bytes, buffer);
  if (!offsets) return offsets.error();
  StreamInfo info;
  info.format = format;
  info.fps = header->fps;
  info.frame_count = offsets->size();
  switch (header->chroma) {
    case Chroma::C420:
      info.description = "YUV4MPEG2 4:2:0";
      break;
    case Chroma::C422:
      info.description = "YUV4MPEG2 4:2:2 (chroma averaged to 4:2:0)";
      break;
    case Chroma::C444:
      info.description = "YUV4MPEG2 4:4:4 (chroma averaged to 4:2:0)";
      break;
    case Chroma::Mono:
      info.description = "YUV4MPEG2 mono";
      break;
  }
  if (header->full_range) info.description += ", full range (read as limited, stfx's YUV range)";
  if (header->rate_unknown) info.description += ", frame rate unknown (F0:0: 25 assumed)";
  return std::unique_ptr<FrameReader>(
      std::make_unique<Y4mReader>(std::move(*file), std::move(info), std::move(*offsets), *header));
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
