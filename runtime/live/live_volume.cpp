#include "live/live_volume.h"

#include <string>

namespace stfx {

Result<LiveVolume> LiveVolume::create(const PlaneLayout& layout, int capacity, MemoryBudget& budget, VoxelOrder order) {
  if (layout.channels < 1 || layout.channels > 4) {
    return internal_error("rolling buffer: 1 to 4 channels, got " + std::to_string(layout.channels));
  }
  if (capacity < 1) return bad_input("rolling buffer: capacity must be at least 1");
  auto volume = Volume::create(layout, static_cast<std::size_t>(capacity), budget, "rolling buffer", order);
  if (!volume) return volume.error();
  return adopt(std::move(volume.value()));
}

LiveVolume LiveVolume::adopt(Volume&& volume) {
  LiveVolume live;
  live.capacity_ = static_cast<int>(volume.capacity());
  live.volume_ = std::move(volume);
  live.ages_.assign(static_cast<std::size_t>(live.capacity_), nullptr);
  live.in_order_.assign(static_cast<std::size_t>(live.capacity_), nullptr);
  if (!live.empty()) live.rebuild_tables();
  return live;
}

void LiveVolume::push(const std::uint8_t* pixels) {
  volume_.push(pixels);
  rebuild_tables();
}

void fill_ring_tables(const VolumeView& held, std::vector<const std::uint8_t*>& ages,
                      std::vector<const std::uint8_t*>& in_order) {
  const int capacity = static_cast<int>(ages.size());
  for (int age = 0; age < capacity; ++age) {
    ages[static_cast<std::size_t>(age)] = held.frames[held.depth - 1 - (age < held.depth ? age : held.depth - 1)];
  }
  for (int t = 0; t < capacity && t < static_cast<int>(in_order.size()); ++t)
    in_order[static_cast<std::size_t>(t)] = ages[static_cast<std::size_t>(capacity - 1 - t)];
}

void LiveVolume::rebuild_tables() {
  fill_ring_tables(volume_.view(), ages_, in_order_);
}

VolumeView LiveVolume::view() const {
  VolumeView v = volume_.view();  // the storage's strides, our own frame table
  v.depth = capacity_;
  v.frames = in_order_.data();
  return v;
}

VolumeView LiveVolume::held_view() const {
  VolumeView v = volume_.view();
  v.depth = size();
  v.frames = in_order_.data() + (capacity_ - size());
  return v;
}

}  // namespace stfx
