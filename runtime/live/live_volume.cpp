#include "live/live_volume.h"

#include <string>

namespace stfx {

Result<LiveVolume> LiveVolume::create(const FrameFormat& format, const LiveVolumeOptions& options,
                                      MemoryBudget& budget) {
  if (format.model != ColourModel::Rgb) {
    return internal_error("rolling buffer: the live pipeline works in RGB, got " + to_string(format.model));
  }
  if (options.capacity < 2) return bad_input("buffer.frames must be at least 2");
  if (options.step < 1) return bad_input("buffer.step must be at least 1");
  auto volume = Volume::create(format.plane(0), static_cast<std::size_t>(options.capacity), budget, "rolling buffer");
  if (!volume) return volume.error();
  LiveVolume live;
  live.format_ = format;
  live.volume_ = std::move(volume.value());
  live.capacity_ = options.capacity;
  live.step_ = options.step;
  live.prefill_ = options.prefill;
  live.ages_.assign(static_cast<std::size_t>(options.capacity), nullptr);
  live.in_order_.assign(static_cast<std::size_t>(options.capacity), nullptr);
  return live;
}

bool LiveVolume::offer(const Frame& frame) {
  const std::uint64_t index = offered_++;
  if (index % static_cast<std::uint64_t>(step_) != 0) return false;
  const std::uint8_t* pixels = frame.planes[0].pixels.data();
  if (volume_.size() == 0 && prefill_) {
    for (int k = 0; k < capacity_; ++k) volume_.push(pixels);
  } else {
    volume_.push(pixels);
  }
  rebuild_tables();
  return true;
}

void LiveVolume::rebuild_tables() {
  const int held = size();
  for (int age = 0; age < capacity_; ++age) {
    ages_[static_cast<std::size_t>(age)] = volume_.frame_by_age(static_cast<std::size_t>(age < held ? age : held - 1));
  }
  for (int t = 0; t < capacity_; ++t)
    in_order_[static_cast<std::size_t>(t)] = ages_[static_cast<std::size_t>(capacity_ - 1 - t)];
}

VolumeView LiveVolume::view() const {
  const PlaneLayout& layout = volume_.layout();
  return VolumeView{layout.width, layout.height, layout.channels, layout.row_bytes(), capacity_, in_order_.data()};
}

}  // namespace stfx
