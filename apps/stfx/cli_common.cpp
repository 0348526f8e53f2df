#include "cli_common.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "core/interrupt.h"
#include "sampling/colour.h"

namespace stfx::cli {

namespace fs = std::filesystem;

// One line, whatever a bad file put into the message: control bytes
// (newlines, NULs, escapes) are shown as \xNN instead of being echoed.
std::string escaped(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", byte);
      out += hex;
    } else {
      out += c;
    }
  }
  return out;
}

int report(const Error& error) {
  const std::string line = "stfx: " + escaped(error.message) + "\n";
  std::fwrite(line.data(), 1, line.size(), stderr);
  switch (error.kind) {
    case ErrorKind::BadInput:
      return kExitBadInput;
    case ErrorKind::Io:
      return kExitIo;
    case ErrorKind::Interrupted:
      return 128 + interrupt_signal();
    case ErrorKind::Internal:
      break;
  }
  return kExitInternal;
}

namespace {

bool parse_int(const std::string& text, int& out) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size();
}

bool parse_double(const std::string& text, double& out) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size() && std::isfinite(out);
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t pos = text.find(separator, start);
    parts.push_back(text.substr(start, pos == std::string::npos ? std::string::npos : pos - start));
    if (pos == std::string::npos) break;
    start = pos + 1;
  }
  return parts;
}

}  // namespace

Result<Size2> parse_size(const std::string& text, const std::string& option) {
  const auto parts = split(text, 'x');
  Size2 size;
  if (parts.size() != 2 || !parse_int(parts[0], size.width) || !parse_int(parts[1], size.height) || size.width <= 0 ||
      size.height <= 0 || size.width > 32768 || size.height > 32768) {
    return bad_input(option + ": '" + text + "' is not a size WxH (e.g. 640x480, each side 1..32768)");
  }
  return size;
}

Result<Plane> parse_plane_argument(const std::string& text, const std::string& option) {
  const auto fail = [&](const std::string& why) {
    return bad_input(option + ": '" + text + "' " + why + " (expected 'ox,oy,ot;ux,uy,ut;vx,vy,vt')");
  };
  const auto groups = split(text, ';');
  if (groups.size() != 3) return fail("needs three groups separated by ';'");
  glm::dvec3 vectors[3];
  for (std::size_t g = 0; g < 3; ++g) {
    const auto numbers = split(groups[g], ',');
    if (numbers.size() != 3) return fail("needs three numbers in group " + std::to_string(g + 1));
    for (std::size_t k = 0; k < 3; ++k) {
      double value = 0;
      if (!parse_double(numbers[k], value)) return fail("has '" + numbers[k] + "', not a finite number");
      vectors[g][static_cast<int>(k)] = value;
    }
  }
  if (vectors[1] == glm::dvec3(0) || vectors[2] == glm::dvec3(0)) return fail("has a zero axis");
  return plane_from_axes(vectors[0], vectors[1], vectors[2]);
}

Result<InputFormat> parse_input_format(const std::string& text) {
  if (text == "auto") return InputFormat::Auto;
  if (text == "qcif") return InputFormat::Qcif;
  if (text == "yuv420") return InputFormat::Yuv420;
  if (text == "y4m") return InputFormat::Y4m;
  if (text == "raw") return InputFormat::Raw;
  return bad_input("--format: '" + text + "' is not one of qcif, yuv420, y4m, raw");
}

Result<CameraKind> parse_camera_kind(const std::string& text) {
  if (text == "auto") return CameraKind::Auto;
  if (text == "fixed") return CameraKind::Fixed;
  if (text == "moving") return CameraKind::Moving;
  return bad_input("--camera: '" + text + "' is not one of auto, fixed, moving");
}

Result<InputOptions> input_options(const InputArguments& args) {
  InputOptions options;
  auto format = parse_input_format(args.format);
  if (!format) return format.error();
  options.format = *format;
  options.autorotate = !args.no_autorotate;
  if (!args.yuv.empty()) {
    auto size = parse_size(args.yuv, "--yuv");
    if (!size) return size.error();
    options.yuv_size = *size;
  }
  return options;
}

Result<MemoryBudget> memory_budget(const InputArguments& args) {
  if (args.memory_budget.empty()) return MemoryBudget::from_physical_ram();
  return MemoryBudget::parse(args.memory_budget);
}

Result<ClipInput> clip_input(const InputArguments& args, const std::string& frames) {
  auto options = input_options(args);
  if (!options) return options.error();
  auto budget = memory_budget(args);
  if (!budget) return budget.error();
  ClipInput input{*options, *budget, {}};
  if (!frames.empty()) {
    auto parsed = parse_frame_range(frames);
    if (!parsed) return parsed.error();
    input.range = *parsed;
  }
  return input;
}

std::string count_of(std::size_t count, const std::string& noun) {
  return std::to_string(count) + " " + noun + (count == 1 ? "" : "s");
}

namespace {

// The path as it will be opened: absolute, "." and ".." resolved, symlinks of
// its existing part followed.
fs::path resolved(const std::string& path) {
  std::error_code ec;
  fs::path out = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? fs::absolute(path).lexically_normal() : out;
}

}  // namespace

Result<void> check_output_is_not_input(const std::string& input, const std::string& output) {
  const auto refuse = [&](const std::string& why) {
    return bad_input(output + ": " + why + "; writing it would destroy the input (not allowed, even with --force)");
  };
  const fs::path in = resolved(input);
  const fs::path out = resolved(output);
  if (in == out) return refuse("is the input " + input);
  std::error_code ec;
  if (fs::exists(out, ec) && fs::equivalent(in, out, ec)) return refuse("is the input " + input);
  // A sequence written into the folder read as the input.
  if (fs::is_directory(in, ec) && out.parent_path() == in) return refuse("is inside the input folder " + input);
  // Separated YUV: NAME.y reads NAME.u and NAME.v too.
  if (in.extension() == ".y" && out.extension() == ".y" &&
      in.parent_path() / in.stem() == out.parent_path() / out.stem())
    return refuse("is the input " + input);
  return {};
}

Result<void> check_distinct_outputs(const std::string& first, const std::string& second) {
  if (resolved(first) == resolved(second)) {
    return bad_input(second + ": is also the output -o " + first + " (give two different files)");
  }
  return {};
}

bool progress_wanted(bool flag) {
  return flag || ::isatty(STDERR_FILENO) == 1;
}

Progress::Progress(std::string label, std::size_t total, bool enabled)
    : label_(std::move(label)),
      total_(total == 0 ? 1 : total),
      enabled_(enabled),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() {
  done();
}

void Progress::done() {
  if (drawn_) std::fputc('\n', stderr);
  drawn_ = false;
}

namespace {

// "0:07", "1:02:03".
std::string clock_text(double seconds) {
  const long long total = std::llround(std::max(0.0, seconds));
  char text[32];
  if (total >= 3600) {
    std::snprintf(text, sizeof text, "%lld:%02lld:%02lld", total / 3600, total / 60 % 60, total % 60);
  } else {
    std::snprintf(text, sizeof text, "%lld:%02lld", total / 60, total % 60);
  }
  return text;
}

}  // namespace

void Progress::update(std::size_t done) {
  if (!enabled_) return;
  const int percent = static_cast<int>(std::min(done, total_) * 100 / total_);
  if (percent == last_percent_) return;
  last_percent_ = percent;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  std::string timing = " " + clock_text(elapsed);
  if (rate > 0) {
    char text[64];
    std::snprintf(text, sizeof text, ", %.1f/s", rate);
    timing += text;
    if (done < total_) timing += ", ETA " + clock_text(static_cast<double>(total_ - done) / rate);
  }
  constexpr int kWidth = 30;
  const int filled = percent * kWidth / 100;
  // \x1b[K clears what a longer earlier line left.
  std::fprintf(stderr, "\r%s %zu/%zu [%.*s%*s] %3d%%%s\x1b[K", label_.c_str(), done, total_, filled,
               "==============================", kWidth - filled, "", percent, timing.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

// The clip as one RGB volume (YUV and grey converted frame by frame), for the
// volume views, which composite colour from interleaved voxels.
Result<Clip> load_clip_with_progress(FrameReader& reader, const std::string& name, const FrameRange& range,
                                     MemoryBudget& budget, std::size_t frames, bool show, VoxelOrder order) {
  Progress progress("loading", frames, show);
  return load_clip(
      reader, name, range, budget, [&](std::size_t done, std::size_t) { progress.update(done); }, order);
}

Result<Volume> rgb_volume(const Clip& clip, MemoryBudget& budget) {
  const FrameFormat rgb_format{clip.format.width, clip.format.height, ColourModel::Rgb};
  auto created = Volume::create(rgb_format.plane(0), static_cast<std::size_t>(clip.depth()), budget,
                                clip.source + " (as RGB for the view)");
  if (!created) return created.error();
  Volume volume = std::move(created.value());
  Frame yuv;
  yuv.allocate(clip.format);
  Frame rgb;
  rgb.allocate(rgb_format);
  for (std::size_t t = 0; t < static_cast<std::size_t>(clip.depth()); ++t) {
    for (std::size_t p = 0; p < clip.components.size(); ++p) {
      const Volume& component = clip.components[p];
      component.copy_rows_at(t, yuv.planes[p].pixels.data());
    }
    convert_frame(yuv, rgb);
    volume.push(rgb.planes[0].pixels.data());
  }
  return volume;
}

void add_input_options(CLI::App& sub, InputArguments& args) {
  sub.add_option("--format", args.format, "force the input format: qcif, yuv420, y4m, raw");
  sub.add_option("--yuv", args.yuv, "frame size WxH of headerless YUV inputs");
  sub.add_option("--memory-budget", args.memory_budget, "memory limit for volumes (default 75% of RAM)");
  sub.add_flag("--no-autorotate", args.no_autorotate,
               "videos: keep the stored orientation instead of applying the rotation players apply");
}

void add_video_options(CLI::App& sub, std::string& codec, int& crf) {
  sub.add_option("--codec", codec,
                 "video outputs: h264 | hevc | vp9 | av1 | prores | ffv1 (or an FFmpeg encoder name); default: the "
                 "container's (VP9 for .webm, H.264 for .mp4/.mkv/.mov)");
  sub.add_option("--crf", crf, "video quality, lower is better (H.264/HEVC 0..51, default 18; VP9/AV1 0..63, 31/30)")
      ->check(CLI::Range(0, 255));
}

CLI::Option* add_threads_option(CLI::App& sub, int& threads, const std::string& help) {
  return sub.add_option("--threads", threads, help)->check(CLI::Range(0, kMaxThreads));
}

int worker_threads(int requested) {
  if (requested > 0) return std::min(requested, kMaxThreads);
  return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, static_cast<unsigned>(kMaxThreads)));
}

void warn_if_reduced(const std::string& input, const StreamInfo& info) {
  if (info.source_bits > 8) {
    spdlog::warn("{}: {}-bit source, processed at 8 bits (volumes hold 8 bits per sample)", input, info.source_bits);
  }
}

}  // namespace stfx::cli
