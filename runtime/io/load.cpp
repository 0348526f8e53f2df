#include "io/load.h"

#include <charconv>
#include <cstring>

#include "core/checked.h"
#include "core/interrupt.h"

namespace stfx {

namespace {

std::optional<std::size_t> parse_count(const std::string& text) {
  std::size_t value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

}  // namespace

Result<FrameRange> parse_frame_range(const std::string& text) {
  const auto colon = text.find(':');
  const auto fail = [&] {
    return bad_input("--frames: '" + text + "' is not a range A:B (frames A to B-1; A: or :B allowed)");
  };
  if (colon == std::string::npos) return fail();
  const std::string a = text.substr(0, colon);
  const std::string b = text.substr(colon + 1);
  FrameRange range;
  if (!a.empty()) {
    const auto first = parse_count(a);
    if (!first) return fail();
    range.first = *first;
  }
  if (!b.empty()) {
    const auto end = parse_count(b);
    if (!end) return fail();
    range.end = *end;
  }
  if (range.end && *range.end <= range.first) {
    return bad_input("--frames: '" + text + "' selects no frames (B must be greater than A)");
  }
  return range;
}

std::size_t frames_selected(const FrameRange& range, std::size_t available) {
  const std::size_t end = range.end ? std::min(*range.end, available) : available;
  return end > range.first ? end - range.first : 0;
}

std::string to_string(const FrameRange& range) {
  return std::to_string(range.first) + ":" + (range.end ? std::to_string(*range.end) : std::string());
}

Result<std::size_t> checked_frames(const FrameRange& range, std::size_t available, const std::string& name) {
  const auto has = [&] {
    if (available == 0) return std::string("it has no frames");
    return "it has " + std::to_string(available) +
           (available == 1 ? " frame (0)" : " frames (0.." + std::to_string(available - 1) + ")");
  };
  if (range.first >= available || (range.end && *range.end > available)) {
    return bad_input(name + ": --frames " + to_string(range) + " reaches past the end: " + has());
  }
  return frames_selected(range, available);
}

std::optional<std::uint64_t> clip_bytes(const StreamInfo& info, const FrameRange& range) {
  if (!info.frame_count) return std::nullopt;
  const std::size_t frames = frames_selected(range, *info.frame_count);
  std::uint64_t total = 0;
  for (int p = 0; p < info.format.plane_count(); ++p) {
    const auto bytes = Volume::bytes_needed(info.format.plane(p), frames);
    if (!bytes) return std::nullopt;
    const auto sum = checked_add(total, *bytes);
    if (!sum) return std::nullopt;
    total = *sum;
  }
  return total;
}

Result<Clip> load_clip(FrameReader& reader, const std::string& name, const FrameRange& range, MemoryBudget& budget,
                       const std::function<void(std::size_t, std::size_t)>& progress, VoxelOrder order) {
  const StreamInfo& info = reader.info();
  if (!info.frame_count) return bad_input(name + ": cannot tell how many frames it has");
  auto selected = checked_frames(range, *info.frame_count, name);
  if (!selected) return selected.error();
  const std::size_t frames = *selected;
  const auto total = clip_bytes(info, range);
  if (!total) return bad_input(name + ": its size overflows");
  // Claim the whole clip first so that nothing is allocated when it cannot fit.
  STFX_TRY(budget.reserve(*total, name));
  budget.release(*total);

  Clip clip;
  clip.format = info.format;
  clip.fps = info.fps;
  clip.source = name;
  const char* plane_names[] = {"", " (U)", " (V)"};
  for (int p = 0; p < info.format.plane_count(); ++p) {
    auto volume = Volume::create(info.format.plane(p), frames, budget, name + plane_names[p], order);
    if (!volume) return volume.error();
    clip.components.push_back(std::move(volume.value()));
  }

  if (range.first > 0) STFX_TRY(reader.skip(range.first));
  Frame frame;
  frame.allocate(info.format);
  for (std::size_t k = 0; k < frames; ++k) {
    if (interrupted()) return interrupted_error(name + ": " + interrupt_name() + " while loading; nothing was written");
    auto got = reader.read(frame);
    if (!got) return got.error();
    if (!*got) {
      const std::size_t decoded = range.first + k;
      std::string hint = "; give --frames " + to_string(FrameRange{range.first, decoded}) + " to use those";
      if (k == 0) hint.clear();
      std::string why = name + ": only " + std::to_string(decoded) + " of its " + std::to_string(*info.frame_count);
      why += " frames could be read (a damaged or cut file?)";
      why += hint;
      return bad_input(why);
    }
    for (int p = 0; p < info.format.plane_count(); ++p) {
      clip.components[static_cast<std::size_t>(p)].push(frame.planes[static_cast<std::size_t>(p)].pixels.data());
    }
    if (progress) progress(k + 1, frames);
  }
  return clip;
}

}  // namespace stfx
