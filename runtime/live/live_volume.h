// The rolling STV: the last `capacity` frames pushed, addressed by age (0 =
// the newest). Wraps the foundation's ring Volume (one copy per frame, no
// allocation) and keeps the one age table every CPU sampler reads (the
// software renderer's planes, time maps and Liquid Time): an age beyond the
// frames held gives the oldest frame held, never uninitialised memory.
// Which input frames are pushed (buffer.step, buffer.prefill) is the
// intake's business (live/frame_intake.h), not the ring's.
#pragma once

#include <cstdint>
#include <vector>

#include "core/memory_budget.h"
#include "core/result.h"
#include "stv/frame.h"
#include "stv/volume.h"

namespace stfx {

// The ring's two frame tables over `held` (frames in time order, t = 0 the
// oldest held, depth >= 1): ages[a] = the frame of age a, in_order[t] = the
// frame at t of a ring of ages.size() frames (t = size - 1 the newest),
// both clamped to the oldest frame held. No allocation: both keep their
// size (the ring's capacity). Every CPU sampler of a ring builds its tables
// here (LiveVolume, the VolumePro board's resident voxels).
void fill_ring_tables(const VolumeView& held, std::vector<const std::uint8_t*>& ages,
                      std::vector<const std::uint8_t*>& in_order);

class LiveVolume {
 public:
  // `layout`: 1 to 4 channels of 8 bits; capacity >= 1. `order`: how
  // the frames are stored (stv/volume.h: Rows, or the strips the CPU
  // resampler reads fastest).
  static Result<LiveVolume> create(const PlaneLayout& layout, int capacity, MemoryBudget& budget,
                                   VoxelOrder order = VoxelOrder::Rows);
  // A loaded volume taken over whole (an offline clip): no copy.
  static LiveVolume adopt(Volume&& volume);

  // The newest frame (layout().bytes() bytes, rows packed) replaces the
  // oldest once full. No allocation.
  void push(const std::uint8_t* pixels);

  [[nodiscard]] const PlaneLayout& layout() const { return volume_.layout(); }
  [[nodiscard]] VoxelOrder order() const { return volume_.order(); }
  [[nodiscard]] int capacity() const { return capacity_; }
  [[nodiscard]] int size() const { return static_cast<int>(volume_.size()); }
  [[nodiscard]] bool empty() const { return volume_.size() == 0; }

  // The frame of age `age`, clamped to [0, size() - 1]. Requires !empty().
  [[nodiscard]] const std::uint8_t* frame_by_age(int age) const {
    return ages_[static_cast<std::size_t>(age < 0 ? 0 : (age >= size() ? size() - 1 : age))];
  }
  // Age-ordered frame table (ages()[a] = frame of age a), capacity() entries,
  // the ones past size() pointing at the oldest frame held. Valid until the
  // next push(). Frames are stored in order(): rows packed only for Rows.
  [[nodiscard]] const std::uint8_t* const* ages() const { return ages_.data(); }

  // The volume in time order for the resampler: depth = capacity(),
  // t = capacity() - 1 - age, clamped as frame_by_age. Valid until the next push().
  [[nodiscard]] VolumeView view() const;
  // Only the frames held, in time order (depth = size(), t = 0 the oldest
  // held): what a volume view shows. Valid until the next push().
  [[nodiscard]] VolumeView held_view() const;

 private:
  void rebuild_tables();

  Volume volume_;
  int capacity_ = 0;
  std::vector<const std::uint8_t*> ages_;      // capacity entries
  std::vector<const std::uint8_t*> in_order_;  // capacity entries, oldest first
};

}  // namespace stfx
