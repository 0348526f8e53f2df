#include "cli_common.h"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "sampling/colour.h"

namespace stfx::cli {

int report(const Error& error) {
  std::fprintf(stderr, "stfx: %s\n", error.message.c_str());
  return error.kind == ErrorKind::BadInput ? kExitBadInput : kExitInternal;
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

Result<InputOptions> input_options(const InputArguments& args) {
  InputOptions options;
  auto format = parse_input_format(args.format);
  if (!format) return format.error();
  options.format = *format;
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

bool progress_wanted(bool flag) {
  return flag || ::isatty(STDERR_FILENO) == 1;
}

Progress::Progress(std::string label, std::size_t total, bool enabled)
    : label_(std::move(label)), total_(total == 0 ? 1 : total), enabled_(enabled) {}

Progress::~Progress() {
  if (drawn_) std::fputc('\n', stderr);
}

void Progress::update(std::size_t done) {
  if (!enabled_) return;
  const int percent = static_cast<int>(done * 100 / total_);
  if (percent == last_percent_) return;
  last_percent_ = percent;
  constexpr int kWidth = 30;
  const int filled = percent * kWidth / 100;
  std::fprintf(stderr, "\r%s %zu/%zu [%.*s%*s] %3d%%", label_.c_str(), done, total_, filled,
               "==============================", kWidth - filled, "", percent);
  std::fflush(stderr);
  drawn_ = true;
}

// The clip as one RGB volume (YUV and grey converted frame by frame), for the
// volume views, which composite colour from interleaved voxels.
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
}

}  // namespace stfx::cli
