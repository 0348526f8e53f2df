#include "file/file_source.h"

#include <cmath>
#include <cstdint>
#include <utility>

#include "io/binary_file.h"
#include "sampling/colour.h"
#include "scaler.h"
#include "spec_params.h"

namespace stfx::capture {

namespace {

Result<InputFormat> format_param(const SourceSpec& spec) {
  const std::string* value = spec.param("format");
  if (value == nullptr || *value == "auto") return InputFormat::Auto;
  if (*value == "qcif") return InputFormat::Qcif;
  if (*value == "yuv420") return InputFormat::Yuv420;
  if (*value == "y4m") return InputFormat::Y4m;
  if (*value == "raw") return InputFormat::Raw;
  return spec_error(spec, "format=" + io::printable(*value) + " is not one of auto, qcif, yuv420, y4m, raw");
}

// Frames go reader -> [colour conversion] -> [scaling] -> caller; each stage
// that is needed writes into a buffer made at open, and a stage that is not
// needed is skipped, so an RGB file at its own size is read straight into
// the caller's frame.
class FileSource final : public FrameSource {
 public:
  FileSource(SourceSpec spec, FileSourceOptions options, std::unique_ptr<FrameReader> reader, SourceInfo info,
             std::optional<FrameScaler> scaler)
      : spec_(std::move(spec)),
        options_(std::move(options)),
        reader_(std::move(reader)),
        info_(std::move(info)),
        scaler_(std::move(scaler)) {
    const FrameFormat& read_format = reader_->info().format;
    needs_conversion_ = read_format.model != ColourModel::Rgb;
    decoded_.allocate(read_format);
    rgb_.allocate(FrameFormat{read_format.width, read_format.height, ColourModel::Rgb});
  }

  [[nodiscard]] const SourceInfo& info() const override { return info_; }

  Result<bool> next(Frame& frame, double& timestamp) override {
    frame.allocate(info_.format);  // a no-op when the caller did it (the contract)
    const bool direct = !needs_conversion_ && !scaler_;
    for (;;) {
      auto got = reader_->read(direct ? frame : decoded_);
      if (!got) return got.error();
      if (*got) break;
      if (!options_.loop) return false;
      // A file that yields nothing would make looping spin without end.
      if (frames_this_pass_ == 0) return spec_error(spec_, "the file has no frames to loop");
      STFX_TRY(restart());
    }
    if (!direct) {
      const Frame* rgb = &decoded_;
      if (needs_conversion_) {
        Frame& converted = scaler_ ? rgb_ : frame;
        convert_frame(decoded_, converted);
        rgb = &converted;
      }
      if (scaler_) scaler_->scale(*rgb, frame);
    }
    timestamp = static_cast<double>(index_) / info_.fps;
    ++index_;
    ++frames_this_pass_;
    return true;
  }

 private:
  // Readers cannot rewind, so a loop reopens the file; this allocates, but
  // once per pass, not per frame.
  Result<void> restart() {
    auto reader = open_reader(options_.path, options_.input);
    if (!reader) return reader.error();
    if ((*reader)->info().format != reader_->info().format) {
      return spec_error(spec_, "the file changed its frame format while looping");
    }
    reader_ = std::move(*reader);
    frames_this_pass_ = 0;
    return {};
  }

  SourceSpec spec_;
  FileSourceOptions options_;
  std::unique_ptr<FrameReader> reader_;
  SourceInfo info_;
  std::optional<FrameScaler> scaler_;
  bool needs_conversion_ = false;
  Frame decoded_;  // in the reader's format
  Frame rgb_;      // converted, before scaling
  std::uint64_t index_ = 0;
  std::uint64_t frames_this_pass_ = 0;
};

}  // namespace

Result<FileSourceOptions> file_source_options(const SourceSpec& spec) {
  STFX_TRY(check_known_params(spec, {"loop", "fps", "format", "yuv", "size"}));
  FileSourceOptions options;
  options.path = spec.target;
  auto loop = flag_param(spec, "loop");
  if (!loop) return loop.error();
  options.loop = loop->value_or(false);
  auto fps = number_param(spec, "fps", kMinFps, kMaxFps);
  if (!fps) return fps.error();
  options.fps = *fps;
  auto format = format_param(spec);
  if (!format) return format.error();
  options.input.format = *format;
  // Headerless YUV may be any size a reader accepts, down to 1x1.
  auto yuv = size_param(spec, "yuv", SizeLimits{1, 32768, 1, 32768});
  if (!yuv) return yuv.error();
  options.input.yuv_size = *yuv;
  auto size = size_param(spec, "size");
  if (!size) return size.error();
  options.size = *size;
  return options;
}

Result<std::unique_ptr<FrameSource>> open_file_source(const SourceSpec& spec, const SourceOpenOptions& open_options) {
  auto options = file_source_options(spec);
  if (!options) return options.error();
  auto reader = open_reader(options->path, options->input);
  if (!reader) return reader.error();
  const StreamInfo& stream = (*reader)->info();

  SourceInfo info;
  const bool file_rate_ok = std::isfinite(stream.fps) && stream.fps > 0;
  info.fps = options->fps.value_or(file_rate_ok ? stream.fps : 25.0);
  info.format = FrameFormat{stream.format.width, stream.format.height, ColourModel::Rgb};
  if (open_options.size) {
    info.format.width = open_options.size->first;
    info.format.height = open_options.size->second;
  } else if (options->size) {
    info.format.width = options->size->width;
    info.format.height = options->size->height;
  }
  std::optional<FrameScaler> scaler;
  const FrameFormat rgb_read{stream.format.width, stream.format.height, ColourModel::Rgb};
  if (info.format != rgb_read) {
    auto made = FrameScaler::create(rgb_read, info.format, "source \"" + spec.text + "\"");
    if (!made) return made.error();
    scaler.emplace(std::move(*made));
  }
  info.description = "file:" + options->path + " (" + stream.description + ") at " + rate_text(info.fps) + " fps";
  if (scaler)
    info.description += ", scaled to " + std::to_string(info.format.width) + "x" + std::to_string(info.format.height);
  if (options->loop) info.description += ", looped";
  info.live = false;
  return std::unique_ptr<FrameSource>(
      std::make_unique<FileSource>(spec, std::move(*options), std::move(*reader), std::move(info), std::move(scaler)));
}

}  // namespace stfx::capture
