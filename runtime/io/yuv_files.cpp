// Headerless YUV 4:2:0: planar files (standard QCIF, .yuv: Y, U, V per frame)
// and separated QCIF (NAME.y, NAME.u, NAME.v: one plane per file, thesis
// 5.4.1.3).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_output.h"
#include "core/checked.h"
#include "io/binary_file.h"
#include "io/readers_writers.h"

namespace stfx::io {

namespace {

namespace fs = std::filesystem;

std::string size_text(const FrameFormat& format) {
  return std::to_string(format.width) + "x" + std::to_string(format.height);
}

// ---------------------------------------------------------------- planar

// Writes frames of `format` plane by plane to one or more files: with one file
// every plane goes to it (planar), with three each plane has its own
// (separated). Outputs are temporaries until finish().
class YuvWriter final : public FrameWriter {
 public:
  YuvWriter(std::string path, FrameFormat format, AtomicOutputs outputs, std::vector<OutputFile> files,
            std::vector<std::string> stale)
      : path_(std::move(path)),
        format_(format),
        outputs_(std::move(outputs)),
        files_(std::move(files)),
        stale_(std::move(stale)) {}

  [[nodiscard]] const FrameFormat& format() const override { return format_; }

  Result<void> write(const Frame& frame) override {
    if (finished_) return internal_error(path_ + ": write after finish");
    STFX_TRY(check_frame(path_, frame, format_));
    for (int i = 0; i < format_.plane_count(); ++i) {
      OutputFile& file = files_.size() == 1 ? files_[0] : files_[static_cast<std::size_t>(i)];
      const Image& plane = frame.planes[static_cast<std::size_t>(i)];
      STFX_TRY(file.write(plane.pixels.data(), plane.layout.bytes()));
    }
    return {};
  }

  Result<void> finish() override {
    if (finished_) return {};
    for (OutputFile& file : files_) STFX_TRY(file.close());
    STFX_TRY(outputs_.commit());
    finished_ = true;
    // A grey .y written over an old colour one: its old .u/.v would make it
    // read as colour (and fail for a different frame count).
    for (const std::string& name : stale_) {
      std::error_code ec;
      fs::remove(name, ec);
      if (ec) return internal_error(name + ": cannot remove the old chroma file: " + ec.message());
    }
    return {};
  }

 private:
  std::string path_;
  FrameFormat format_;
  AtomicOutputs outputs_;
  std::vector<OutputFile> files_;
  std::vector<std::string> stale_;
  bool finished_ = false;
};

// ---------------------------------------------------------------- separated

struct PlaneFiles {
  std::string y, u, v;
};

// NAME.y -> NAME.u, NAME.v (upper case kept: NAME.Y -> NAME.U, NAME.V).
PlaneFiles plane_files(const std::string& y_path) {
  const fs::path path(y_path);
  const bool upper = path.extension() == ".Y";
  return {y_path, fs::path(path).replace_extension(upper ? ".U" : ".u").string(),
          fs::path(path).replace_extension(upper ? ".V" : ".v").string()};
}

class SeparatedYuvReader final : public FrameReader {
 public:
  SeparatedYuvReader(std::vector<InputFile> files, StreamInfo info)
      : files_(std::move(files)), info_(std::move(info)) {}

  [[nodiscard]] const StreamInfo& info() const override { return info_; }

  Result<bool> read(Frame& frame) override {
    if (next_ >= *info_.frame_count) return false;
    frame.allocate(info_.format);
    for (int i = 0; i < info_.format.plane_count(); ++i) {
      Image& plane = frame.planes[static_cast<std::size_t>(i)];
      const std::size_t bytes = plane.layout.bytes();
      const std::uint64_t offset = static_cast<std::uint64_t>(next_) * bytes;  // <= file size
      STFX_TRY(files_[static_cast<std::size_t>(i)].read_exact(offset, plane.pixels.data(), bytes,
                                                              "frame " + std::to_string(next_)));
    }
    ++next_;
    return true;
  }

  Result<void> skip(std::size_t count) override {
    next_ += std::min(count, *info_.frame_count - next_);
    return {};
  }

 private:
  std::vector<InputFile> files_;
  StreamInfo info_;
  std::size_t next_ = 0;
};

// Frames in `file` when each holds one `plane`; errors when not whole.
Result<std::uint64_t> plane_frames(const InputFile& file, const PlaneLayout& plane) {
  const auto bytes = checked_product(static_cast<std::uint64_t>(plane.width), plane.height);
  if (!bytes || *bytes == 0) return bad_input(file.path() + ": plane size overflows");
  if (file.size() == 0) return bad_input(file.path() + ": empty file (no frames)");
  if (file.size() % *bytes != 0) {
    return bad_input(file.path() + ": " + std::to_string(file.size()) + " bytes is not a whole number of " +
                     std::to_string(plane.width) + "x" + std::to_string(plane.height) + " planes (" +
                     std::to_string(*bytes) + " bytes each)");
  }
  return file.size() / *bytes;
}

Result<std::unique_ptr<FrameWriter>> open_yuv_writer(const std::string& path, const FrameFormat& format,
                                                     const OutputOptions& options,
                                                     const std::vector<std::string>& names,
                                                     std::vector<std::string> stale) {
  STFX_TRY(validate_frame_size(path, format.width, format.height));
  for (const std::string& name : names) STFX_TRY(check_may_write(name, options.force));
  for (const std::string& name : stale) {
    std::error_code ec;
    if (!options.force && fs::exists(name, ec)) {
      std::string message = name;
      message += ": exists, and a grey ";
      message += path;
      message += " beside it would read as colour (use --force to remove it)";
      return bad_input(std::move(message));
    }
  }
  AtomicOutputs outputs;
  std::vector<OutputFile> files;
  for (const std::string& name : names) {
    auto file = OutputFile::create(outputs.add(name), name);
    if (!file) return file.error();
    files.push_back(std::move(*file));
  }
  std::erase_if(stale, [](const std::string& name) {
    std::error_code ec;
    return !fs::exists(name, ec);
  });
  return std::unique_ptr<FrameWriter>(
      std::make_unique<YuvWriter>(path, format, std::move(outputs), std::move(files), std::move(stale)));
}

}  // namespace

Result<std::unique_ptr<FrameReader>> open_planar_yuv_reader(const std::string& path, Size2 size) {
  STFX_TRY(validate_frame_size(path, size.width, size.height));
  const FrameFormat format{size.width, size.height, ColourModel::Yuv420};
  const auto frame_bytes = checked_frame_bytes(format);
  if (!frame_bytes) return bad_input(path + ": frame size " + size_text(format) + " overflows");
  auto file = InputFile::open(path);
  if (!file) return file.error();
  if (file->size() == 0) return bad_input(path + ": empty file (no frames)");
  if (file->size() % *frame_bytes != 0) {
    return bad_input(path + ": " + std::to_string(file->size()) + " bytes is not a whole number of " +
                     size_text(format) + " 4:2:0 frames (" + std::to_string(*frame_bytes) + " bytes each)");
  }
  StreamInfo info;
  info.format = format;
  info.fps = 25.0;
  info.frame_count = static_cast<std::size_t>(file->size() / *frame_bytes);
  const bool qcif = size.width == 176 && size.height == 144;
  info.description = "planar YUV 4:2:0 " + size_text(format) + (qcif ? " (QCIF)" : "") + ", 25 fps assumed";
  return make_contiguous_frame_reader(std::move(*file), std::move(info));
}

Result<std::unique_ptr<FrameWriter>> open_planar_yuv_writer(const std::string& path, const FrameFormat& format,
                                                            const OutputOptions& options) {
  if (format.model != ColourModel::Yuv420) {
    return bad_input(path + ": planar YUV output takes YUV 4:2:0 frames, not " + to_string(format.model));
  }
  return open_yuv_writer(path, format, options, {path}, {});
}

Result<std::unique_ptr<FrameReader>> open_separated_yuv_reader(const std::string& y_path, Size2 size) {
  STFX_TRY(validate_frame_size(y_path, size.width, size.height));
  const PlaneFiles names = plane_files(y_path);
  std::error_code ec;
  const bool has_u = fs::exists(names.u, ec);
  const bool has_v = fs::exists(names.v, ec);
  if (has_u != has_v) {
    return bad_input(y_path + ": " + (has_u ? names.v : names.u) + " is missing (beside " +
                     (has_u ? names.u : names.v) + "); separated YUV needs .y, .u and .v, or .y alone for grey");
  }
  const FrameFormat format{size.width, size.height, has_u ? ColourModel::Yuv420 : ColourModel::Grey};
  std::vector<InputFile> files;
  std::vector<std::uint64_t> counts;
  const std::array<std::string, 3> paths{names.y, names.u, names.v};
  for (int i = 0; i < format.plane_count(); ++i) {
    auto file = InputFile::open(paths[static_cast<std::size_t>(i)]);
    if (!file) return file.error();
    auto count = plane_frames(*file, format.plane(i));
    if (!count) return count.error();
    if (i > 0 && *count != counts[0]) {
      return bad_input(file->path() + ": " + std::to_string(*count) + " frames but " + names.y + " has " +
                       std::to_string(counts[0]) + " (" + size_text(format) + ")");
    }
    counts.push_back(*count);
    files.push_back(std::move(*file));
  }
  StreamInfo info;
  info.format = format;
  info.fps = 25.0;
  info.frame_count = static_cast<std::size_t>(counts[0]);
  const bool qcif = size.width == 176 && size.height == 144;
  info.description = std::string(has_u ? "separated YUV 4:2:0 (.y .u .v) " : "separated YUV, luma only (.y) ") +
                     size_text(format) + (qcif ? " (QCIF)" : "") + ", 25 fps assumed";
  return std::unique_ptr<FrameReader>(std::make_unique<SeparatedYuvReader>(std::move(files), std::move(info)));
}

Result<std::unique_ptr<FrameWriter>> open_separated_yuv_writer(const std::string& y_path, const FrameFormat& format,
                                                               const OutputOptions& options) {
  const PlaneFiles names = plane_files(y_path);
  if (format.model == ColourModel::Yuv420)
    return open_yuv_writer(y_path, format, options, {names.y, names.u, names.v}, {});
  if (format.model == ColourModel::Grey) return open_yuv_writer(y_path, format, options, {names.y}, {names.u, names.v});
  return bad_input(y_path + ": separated YUV output takes YUV 4:2:0 or grey frames, not " + to_string(format.model));
}

}  // namespace stfx::io
