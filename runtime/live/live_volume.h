// The rolling STV of the live runtime: the last `capacity` kept frames of the
// input, addressed by age (0 = the newest). Wraps the foundation's ring
// Volume (one copy per kept frame, no allocation) and adds what live mode
// needs:
//  - step K: only every K-th offered frame is kept (a longer time window for
//    the same memory);
//  - prefill: the first frame fills the whole buffer, so effects reaching
//    deep into the past see the scene from the first output frame;
//  - clamping while the buffer fills: an age beyond the frames held gives the
//    oldest frame held, never uninitialised memory.
#pragma once

#include <cstdint>
#include <vector>

#include "core/memory_budget.h"
#include "core/result.h"
#include "stv/frame.h"
#include "stv/volume.h"

namespace stfx {

struct LiveVolumeOptions {
  int capacity = 120;
  int step = 1;
  bool prefill = true;
};

class LiveVolume {
 public:
  // `format` must be ColourModel::Rgb (the live pipeline's format).
  static Result<LiveVolume> create(const FrameFormat& format, const LiveVolumeOptions& options, MemoryBudget& budget);

  // Offers one input frame (planes[0], rows packed); keeps it when it is the
  // step-th since the last kept one (always the very first). Returns whether
  // it was kept. No allocation.
  bool offer(const Frame& frame);

  [[nodiscard]] const FrameFormat& format() const { return format_; }
  [[nodiscard]] int capacity() const { return capacity_; }
  [[nodiscard]] int size() const { return static_cast<int>(volume_.size()); }
  [[nodiscard]] int step() const { return step_; }
  [[nodiscard]] std::uint64_t offered() const { return offered_; }
  [[nodiscard]] bool empty() const { return volume_.size() == 0; }

  // The frame of age `age`, clamped to [0, size() - 1]. Requires !empty().
  [[nodiscard]] const std::uint8_t* frame_by_age(int age) const {
    return ages_[static_cast<std::size_t>(age < 0 ? 0 : (age >= size() ? size() - 1 : age))];
  }
  // Age-ordered frame table (ages()[a] = frame of age a), capacity() entries,
  // the ones past size() pointing at the oldest frame held. Valid until the
  // next offer().
  [[nodiscard]] const std::uint8_t* const* ages() const { return ages_.data(); }

  // The volume in time order for the resampler: depth = capacity(),
  // t = capacity() - 1 - age, clamped as frame_by_age. Valid until the next offer().
  [[nodiscard]] VolumeView view() const;

 private:
  void rebuild_tables();

  FrameFormat format_;
  Volume volume_;
  int capacity_ = 0;
  int step_ = 1;
  bool prefill_ = true;
  std::uint64_t offered_ = 0;
  std::vector<const std::uint8_t*> ages_;      // capacity entries
  std::vector<const std::uint8_t*> in_order_;  // capacity entries, oldest first
};

}  // namespace stfx
