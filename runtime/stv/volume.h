// The spatio-temporal volume (STV) of one component: `capacity` frames of
// W x H x C bytes.
//
// Layout (chosen for sampling speed, see docs/architecture.md): each frame is
// stored row-major with interleaved channels, frames one after another in a
// single allocation (huge-page backed when large), large frames padded by
// under 4 KiB so that frames do not alias in the caches. A sample at (x, y, t) needs
// the 2x2 (linear) or 4x4 (cubic) neighbourhood in two or four frames; with
// interleaved channels one fetch brings every channel of a voxel.
//
// The same type is the offline volume (filled once) and the rolling volume of
// the live runtime: push() copies one frame into the slot of the oldest, never
// allocates. Frames are addressed by absolute index (the push count) or by age
// (0 = newest); the sampler sees them through a VolumeView in time order
// t = 0 (oldest kept) .. depth-1 (newest), which costs no copying: a doubled
// table of slot pointers is offset by the ring's head.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "core/memory_budget.h"
#include "core/result.h"
#include "stv/frame.h"

namespace stfx {

// Borrowed view, valid until the next push() or the volume's destruction.
struct VolumeView {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::size_t row_bytes = 0;
  int depth = 0;                                // frames along t
  const std::uint8_t* const* frames = nullptr;  // frames[t]
};

class Volume {
 public:
  // Bytes past the last frame that sampling kernels may read (never use).
  static constexpr std::size_t kTailPadding = 64;

  // Checks the size with overflow-safe arithmetic, claims it from `budget`,
  // then allocates. `what` names the volume in the error message.
  static Result<Volume> create(PlaneLayout layout, std::size_t capacity, MemoryBudget& budget, std::string_view what);

  // Bytes a volume of this shape costs (frames + padding), nullopt on overflow.
  static std::optional<std::uint64_t> bytes_needed(PlaneLayout layout, std::uint64_t capacity);

  Volume() = default;
  Volume(Volume&&) noexcept = default;
  Volume& operator=(Volume&&) noexcept = default;
  Volume(const Volume&) = delete;
  Volume& operator=(const Volume&) = delete;
  ~Volume() = default;

  // Copies one frame (layout().bytes() bytes, rows packed) in as the newest.
  void push(const std::uint8_t* pixels);
  // Writable slot the next push() would fill; commit_push() makes it the newest.
  // Lets a reader decode straight into the volume (no copy).
  [[nodiscard]] std::uint8_t* next_slot();
  void commit_push();

  [[nodiscard]] const PlaneLayout& layout() const { return layout_; }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  [[nodiscard]] std::size_t size() const;                         // frames held
  [[nodiscard]] std::uint64_t pushed() const { return pushed_; }  // frames ever pushed

  // nullptr when `age` >= size().
  [[nodiscard]] const std::uint8_t* frame_by_age(std::size_t age) const;
  // nullptr when frame `index` was not pushed yet or was overwritten.
  [[nodiscard]] const std::uint8_t* frame_by_index(std::uint64_t index) const;
  // Time order: t = 0 is the oldest frame held.
  [[nodiscard]] const std::uint8_t* frame_at(std::size_t t) const;
  [[nodiscard]] std::uint8_t* mutable_frame_at(std::size_t t);

  [[nodiscard]] VolumeView view() const;

 private:
  struct FreeDeleter {
    void operator()(std::uint8_t* p) const;
  };

  [[nodiscard]] std::size_t head_slot() const;  // slot of the oldest frame held

  PlaneLayout layout_;
  std::size_t capacity_ = 0;
  std::size_t frame_bytes_ = 0;
  std::size_t pitch_ = 0;  // bytes from one slot to the next (frame_bytes_ + padding)
  std::uint64_t pushed_ = 0;
  std::unique_ptr<std::uint8_t, FreeDeleter> storage_;
  std::vector<const std::uint8_t*> slot_table_;  // 2 * capacity entries: slot (k mod capacity)
};

}  // namespace stfx
