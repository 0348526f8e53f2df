// Chooses the reader or writer for a path (see format.h for the rules).
#include "io/format.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>
#include <string_view>

#include "core/text_file.h"
#include "io/readers_writers.h"

namespace stfx {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool is_one_of(std::string_view ext, std::initializer_list<std::string_view> list) {
  return std::find(list.begin(), list.end(), ext) != list.end();
}

bool is_image_extension(std::string_view ext) {
  return is_one_of(ext, {".png", ".jpg",  ".jpeg", ".tif", ".tiff", ".exr",  ".bmp", ".tga",   ".webp", ".hdr",
                         ".dpx", ".pnm",  ".ppm",  ".pgm", ".gif",  ".sgi",  ".rgb", ".iff",   ".psd",  ".jp2",
                         ".j2k", ".heic", ".avif", ".ico", ".cin",  ".fits", ".dds", ".zfile", ".jxl"});
}

bool is_video_extension(std::string_view ext) {
  return is_one_of(ext, {".mp4", ".mkv", ".mov", ".avi", ".webm", ".m4v", ".nut"});
}

bool is_pattern(const std::string& path) {
  return path.find('%') != std::string::npos;
}

constexpr Size2 kQcif{176, 144};

}  // namespace

namespace io {

Result<void> validate_frame_size(const std::string& path, long long width, long long height) {
  if (width <= 0 || height <= 0 || width > kMaxDimension || height > kMaxDimension) {
    return bad_input(path + ": frame size " + std::to_string(width) + "x" + std::to_string(height) + " is outside 1.." +
                     std::to_string(kMaxDimension) + " per side");
  }
  return {};
}

Result<void> check_frame_format(const std::string& path, const FrameFormat& expected, const FrameFormat& got) {
  if (got == expected) return {};
  const auto text = [](const FrameFormat& f) {
    return std::to_string(f.width) + "x" + std::to_string(f.height) + " " + to_string(f.model);
  };
  return internal_error(path + ": frame of " + text(got) + " given to a writer of " + text(expected));
}

}  // namespace io

Result<void> FrameReader::skip(std::size_t count) {
  Frame scratch;
  scratch.allocate(info().format);
  for (std::size_t i = 0; i < count; ++i) {
    auto got = read(scratch);
    if (!got) return got.error();
    if (!*got) break;
  }
  return {};
}

Result<std::unique_ptr<FrameReader>> open_reader(const std::string& path, const InputOptions& options) {
  const std::string ext = lower_extension(path);
  switch (options.format) {
    case InputFormat::Qcif:
      return io::open_planar_yuv_reader(path, options.yuv_size.value_or(kQcif));
    case InputFormat::Yuv420:
      if (!options.yuv_size) return bad_input(path + ": --format yuv420 needs the frame size: --yuv WxH");
      return io::open_planar_yuv_reader(path, *options.yuv_size);
    case InputFormat::Y4m:
      return io::open_y4m_reader(path);
    case InputFormat::Raw:
      return io::open_raw_volume_reader(path);
    case InputFormat::Auto:
      break;
  }
  if (is_pattern(path)) return io::open_image_sequence_reader(path);
  std::error_code ec;
  if (fs::is_directory(path, ec)) return io::open_image_sequence_reader(path);
  if (const std::string problem = file_problem(path); !problem.empty()) return bad_input(path + ": " + problem);
  if (ext == ".y4m") return io::open_y4m_reader(path);
  if (ext == ".qcif") return io::open_planar_yuv_reader(path, options.yuv_size.value_or(kQcif));
  if (ext == ".yuv") {
    if (!options.yuv_size) return bad_input(path + ": a .yuv file has no header; give its frame size with --yuv WxH");
    return io::open_planar_yuv_reader(path, *options.yuv_size);
  }
  if (ext == ".y") return io::open_separated_yuv_reader(path, options.yuv_size.value_or(kQcif));
  if (fs::exists(path + "id", ec)) return io::open_raw_volume_reader(path);
  if (ext == ".raw") {
    return bad_input(path + ": a raw volume needs its description file " + path + "id beside it (thesis 5.4.1.2)");
  }
  if (is_image_extension(ext)) return io::open_image_sequence_reader(path);
  return io::open_video_reader(path, options.autorotate);
}

Result<ColourModel> output_model_for(const std::string& path, ColourModel source) {
  const std::string ext = lower_extension(path);
  if (ext == ".y4m" || ext == ".y") return source == ColourModel::Grey ? ColourModel::Grey : ColourModel::Yuv420;
  if (ext == ".yuv" || ext == ".qcif") return ColourModel::Yuv420;
  if (ext == ".raw") return ColourModel::Grey;
  if (is_video_extension(ext)) return source == ColourModel::Yuv420 ? ColourModel::Yuv420 : ColourModel::Rgb;
  if (ext == ".gif" && !is_pattern(path)) return source == ColourModel::Rgba ? ColourModel::Rgba : ColourModel::Rgb;
  if (is_image_extension(ext)) return source == ColourModel::Yuv420 ? ColourModel::Rgb : source;
  return bad_input(path + ": unknown output format '" + ext +
                   "' (use an image extension such as .png with a %04d pattern, .mp4, .mkv, .y4m, .y, .yuv or .raw)");
}

Result<std::unique_ptr<FrameWriter>> open_writer(const std::string& path, const FrameFormat& format,
                                                 const OutputOptions& options) {
  const std::string ext = lower_extension(path);
  auto expected = output_model_for(path, format.model);
  if (!expected) return expected.error();
  if (ext == ".qcif") {
    return bad_input(path +
                     ": writing standard QCIF is not supported (S-TFX could not either, thesis 5.4.1.1); "
                     "write separated QCIF instead, e.g. -o " +
                     fs::path(path).replace_extension(".y").string() + " (writes .y, .u and .v)");
  }
  if (ext == ".y4m") return io::open_y4m_writer(path, format, options);
  if (ext == ".yuv") return io::open_planar_yuv_writer(path, format, options);
  if (ext == ".y") return io::open_separated_yuv_writer(path, format, options);
  if (ext == ".raw") return io::open_raw_volume_writer(path, format, options);
  if (is_video_extension(ext)) return io::open_video_writer(path, format, options);
  if (ext == ".gif" && !is_pattern(path)) return io::open_animated_gif_writer(path, format, options);
  return io::open_image_sequence_writer(path, format, options);
}

}  // namespace stfx
