// Raw single-component volumes (thesis 5.4.1.2): DATA holds unsigned bytes
// with no header; DATA+"id" describes it, one value a line (Figure 36):
//   image name / dimensionality k / bytes per pixel / k sizes / k spacings / "raw"
// Figure 37's example leaves out the bytes-per-pixel line; the two forms are
// told apart by the line count (2k+3 lines: no such line, 1 byte per pixel).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/atomic_output.h"
#include "core/checked.h"
#include "io/binary_file.h"
#include "io/readers_writers.h"

namespace stfx::io {

namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kMaxIdBytes = std::uint64_t{64} * 1024;

std::string_view trim(std::string_view text) {
  constexpr std::string_view kSpace = " \t\r\v\f";
  const std::size_t first = text.find_first_not_of(kSpace);
  if (first == std::string_view::npos) return {};
  const std::size_t last = text.find_last_not_of(kSpace);
  return text.substr(first, last - first + 1);
}

std::string quoted(std::string_view line) {
  return line.empty() ? "an empty line" : "'" + printable(line) + "'";
}

struct VolumeId {
  std::string name;
  int width = 0;
  int height = 0;
  std::uint64_t frames = 1;
  std::vector<std::string> spacings;  // as written, for the description
};

// Reads and checks PATHid; every problem names PATHid:LINE.
Result<VolumeId> parse_id(const std::string& id_path) {
  auto file = InputFile::open(id_path);
  if (!file) {
    if (file.error().kind != ErrorKind::BadInput) return file.error();
    return bad_input(file.error().message + " (a raw volume needs this description file, thesis 5.4.1.2)");
  }
  if (file->size() > kMaxIdBytes) {
    return bad_input(id_path + ": " + std::to_string(file->size()) + " bytes is too large for an id file");
  }
  std::string text(static_cast<std::size_t>(file->size()), '\0');
  STFX_TRY(file->read_exact(0, text.data(), text.size(), "contents"));

  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start <= text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    lines.push_back(trim(std::string_view(text).substr(start, end - start)));
    start = end + 1;
  }
  while (!lines.empty() && lines.back().empty()) lines.pop_back();

  const auto where = [&](std::size_t line) { return id_path + ":" + std::to_string(line) + ": "; };
  if (lines.empty()) return bad_input(where(1) + "empty id file (expected the image name)");
  if (lines[0].empty()) return bad_input(where(1) + "the image name is empty");
  if (lines.size() < 2) return bad_input(where(2) + "missing line: the dimensionality (2 or 3)");
  const auto k = parse_count(lines[1]);
  if (!k) return bad_input(where(2) + "dimensionality " + quoted(lines[1]) + " is not a whole number");
  if (*k != 2 && *k != 3) {
    return bad_input(where(2) + "dimensionality " + std::to_string(*k) +
                     " is not supported (2: one image, 3: width, height, frames)");
  }
  const std::size_t dims = static_cast<std::size_t>(*k);
  const std::size_t short_form = 2 * dims + 3;  // Figure 37: no bytes-per-pixel line
  const std::size_t long_form = 2 * dims + 4;   // Figure 36
  const std::string form_text = std::to_string(dims) + "-D id file has " + std::to_string(short_form) + " lines (" +
                                std::to_string(long_form) + " with bytes per pixel)";
  if (lines.size() < short_form) {
    return bad_input(where(lines.size() + 1) + "missing line: a " + form_text + ", this one has " +
                     std::to_string(lines.size()));
  }
  if (lines.size() > long_form) {
    return bad_input(where(long_form + 1) + "unexpected line " + quoted(lines[long_form]) + ": a " + form_text);
  }

  std::size_t at = 2;  // index of the next line
  if (lines.size() == long_form) {
    const auto bpp = parse_count(lines[at]);
    if (bpp && *bpp == 2) return bad_input(where(at + 1) + "2 bytes per pixel (16-bit) is not supported yet");
    if (!bpp || *bpp != 1) {
      return bad_input(where(at + 1) + "bytes per pixel must be 1, not " + quoted(lines[at]));
    }
    ++at;
  }

  VolumeId id;
  id.name = std::string(lines[0]);
  static constexpr std::array<const char*, 3> kSizeNames{"width", "height", "frame count"};
  std::array<std::int64_t, 3> sizes{1, 1, 1};
  for (std::size_t d = 0; d < dims; ++d, ++at) {
    const auto value = parse_count(lines[at]);
    if (!value || *value <= 0) {
      return bad_input(where(at + 1) + kSizeNames[d] + " " + quoted(lines[at]) + " is not a positive whole number");
    }
    if (d < 2 && *value > kMaxDimension) {
      return bad_input(where(at + 1) + kSizeNames[d] + " " + std::to_string(*value) + " is above the limit " +
                       std::to_string(kMaxDimension));
    }
    sizes[d] = *value;
  }
  for (std::size_t d = 0; d < dims; ++d, ++at) {
    const auto value = parse_number(lines[at]);
    if (!value || *value <= 0) {
      return bad_input(where(at + 1) + "spacing " + quoted(lines[at]) + " is not a positive finite number");
    }
    id.spacings.push_back(printable(lines[at], 24));
  }
  if (lines[at] != "raw") {
    return bad_input(where(at + 1) + "data format " + quoted(lines[at]) + " is not supported (only 'raw')");
  }
  id.width = static_cast<int>(sizes[0]);
  id.height = static_cast<int>(sizes[1]);
  id.frames = static_cast<std::uint64_t>(sizes[2]);
  STFX_TRY(validate_frame_size(id_path, id.width, id.height));
  return id;
}

class RawVolumeWriter final : public FrameWriter {
 public:
  RawVolumeWriter(std::string path, FrameFormat format, AtomicOutputs outputs, OutputFile data, std::string id_temp)
      : path_(std::move(path)),
        format_(format),
        outputs_(std::move(outputs)),
        data_(std::move(data)),
        id_temp_(std::move(id_temp)) {}

  [[nodiscard]] const FrameFormat& format() const override { return format_; }

  Result<void> write(const Frame& frame) override {
    if (!data_.is_open()) return internal_error(path_ + ": write after finish");
    STFX_TRY(write_frame_planes(data_, path_, frame, format_));
    ++frames_;
    return {};
  }

  Result<void> finish() override {
    if (!data_.is_open()) return internal_error(path_ + ": finish called twice");
    if (frames_ == 0) return bad_input(path_ + ": no frames to write (a raw volume needs at least one)");
    STFX_TRY(data_.close());
    std::string name = fs::path(path_).stem().string();
    for (char& c : name) {
      if (c == '\n' || c == '\r') c = '_';
    }
    if (name.empty()) name = "volume";
    const std::string text = name + "\n3\n1\n" + std::to_string(format_.width) + "\n" + std::to_string(format_.height) +
                             "\n" + std::to_string(frames_) + "\n1.0\n1.0\n1.0\nraw\n";
    auto id = OutputFile::create(id_temp_, path_ + "id");
    if (!id) return id.error();
    STFX_TRY(id->write(text));
    STFX_TRY(id->close());
    return outputs_.commit();
  }

 private:
  std::string path_;
  FrameFormat format_;
  AtomicOutputs outputs_;
  OutputFile data_;
  std::string id_temp_;
  std::uint64_t frames_ = 0;
};

}  // namespace

Result<std::unique_ptr<FrameReader>> open_raw_volume_reader(const std::string& path) {
  const std::string id_path = path + "id";
  auto id = parse_id(id_path);
  if (!id) return id.error();
  const FrameFormat format{id->width, id->height, ColourModel::Grey};
  const auto expected = checked_product(static_cast<std::uint64_t>(id->width), id->height, id->frames);
  const std::string dims =
      std::to_string(id->width) + "x" + std::to_string(id->height) + "x" + std::to_string(id->frames);
  if (!expected) return bad_input(id_path + ": volume size " + dims + " overflows");
  auto file = InputFile::open(path);
  if (!file) return file.error();
  if (file->size() != *expected) {
    return bad_input(path + ": " + std::to_string(file->size()) + " bytes, but " + id_path + " describes " + dims +
                     " at 1 byte per pixel (" + std::to_string(*expected) + " bytes)");
  }
  StreamInfo info;
  info.format = format;
  info.fps = 25.0;
  info.frame_count = static_cast<std::size_t>(id->frames);
  info.description = "raw volume '" + printable(id->name) + "' " + dims + ", spacing";
  for (const std::string& spacing : id->spacings) info.description += " " + spacing;
  info.description += ", 25 fps assumed";
  return make_contiguous_frame_reader(std::move(*file), std::move(info));
}

Result<std::unique_ptr<FrameWriter>> open_raw_volume_writer(const std::string& path, const FrameFormat& format,
                                                            const OutputOptions& options) {
  if (format.model != ColourModel::Grey) {
    return bad_input(path + ": a raw volume stores grey frames, not " + to_string(format.model));
  }
  STFX_TRY(validate_frame_size(path, format.width, format.height));
  const std::string id_path = path + "id";
  STFX_TRY(check_may_write(path, options.force));
  STFX_TRY(check_may_write(id_path, options.force));
  AtomicOutputs outputs;
  auto data = OutputFile::create(outputs.add(path), path);
  if (!data) return data.error();
  std::string id_temp = outputs.add(id_path);
  return std::unique_ptr<FrameWriter>(
      std::make_unique<RawVolumeWriter>(path, format, std::move(outputs), std::move(*data), std::move(id_temp)));
}

}  // namespace stfx::io
