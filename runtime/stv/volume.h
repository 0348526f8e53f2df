// The spatio-temporal volume (STV) of one component: `capacity` frames of
// W x H x C bytes.
//
// Layout (chosen for sampling speed, see docs/architecture.md): channels
// interleaved, frames one after another in a single allocation (huge-page
// backed when large), large frames padded by under 4 KiB so that frames do not
// alias in the caches. A sample at (x, y, t) needs the 2x2 (linear) or 4x4
// (cubic) neighbourhood in two or four frames; with interleaved channels one
// fetch brings every channel of a voxel.
//
// Inside a frame the voxels are in one of two orders (VoxelOrder):
// - Rows: row-major, what every frame consumer reads (GPU uploads, the ray
//   caster, the live effects).
// - Strips: the frame cut into vertical strips of 64 (else 32 or 16) columns,
//   each strip row-major, strips one after another. An oblique plane crosses
//   a frame in a thin diagonal band; in row order each image row of the band
//   is another 4 KiB page (a TLB miss, and on a VM a nested page walk), in
//   strips of 64 RGB columns a page holds 21 rows of the band. The offline
//   resampler reads this order (it measured 2.3x fewer stalls on the
//   benchmark plane); it costs no memory (the strip width divides the frame
//   width, else the volume keeps rows).
// - NarrowStrips: strips of 16 columns. Rows y and y + 1 of a 16-column RGB
//   strip are 48 bytes apart, so a linear footprint's two rows mostly share a
//   cache line: linear sampling reads about half the lines of Strips. Cubic's
//   four x taps straddle two strips 3 times in 16, so cubic keeps Strips.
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

enum class VoxelOrder { Rows, Strips, NarrowStrips };

// Borrowed view, valid until the next push() or the volume's destruction.
// Voxel (x, y) of frame t starts at frames[t] + voxel_offset(x, y).
struct VolumeView {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::size_t row_bytes = 0;                    // from one row to the next (inside a strip for Strips)
  int depth = 0;                                // frames along t
  const std::uint8_t* const* frames = nullptr;  // frames[t]
  int strip_width = 0;                          // columns per strip, a power of two; 0: row order
  std::size_t strip_bytes = 0;                  // from one strip to the next

  [[nodiscard]] bool rows() const { return strip_width == 0; }
  [[nodiscard]] std::size_t voxel_offset(int x, int y) const {
    const auto c = static_cast<std::size_t>(channels);
    const auto row = static_cast<std::size_t>(y) * row_bytes;
    if (strip_width == 0) return row + static_cast<std::size_t>(x) * c;
    const auto strip = static_cast<std::size_t>(x / strip_width);
    return strip * strip_bytes + row + static_cast<std::size_t>(x % strip_width) * c;
  }
};

// frames[t + 1] - frames[t] when it is the same (and positive) for every t
// of `depth` frames, as in one Volume's allocation not wrapped round its ring:
// kernels may then address frame t as frames[0] + t * pitch. 0 otherwise.
std::size_t even_frame_pitch(const std::uint8_t* const* frames, int depth);

class Volume {
 public:
  // Bytes past the last frame that sampling kernels may read (never use).
  static constexpr std::size_t kTailPadding = 64;

  // Checks the size with overflow-safe arithmetic, claims it from `budget`,
  // then allocates. `what` names the volume in the error message. Strips
  // falls back to Rows where no strip width divides the frame width.
  static Result<Volume> create(PlaneLayout layout, std::size_t capacity, MemoryBudget& budget, std::string_view what,
                               VoxelOrder order = VoxelOrder::Rows);

  // Columns per strip for a frame this wide: for Strips 64, 32 or 16, the
  // widest that divides it into at least two strips, for NarrowStrips 16;
  // 0 when none does (and for Rows).
  static int strip_width_for(int width, VoxelOrder order);

  // Bytes a volume of this shape costs (frames + padding), nullopt on overflow.
  static std::optional<std::uint64_t> bytes_needed(PlaneLayout layout, std::uint64_t capacity);

  Volume() = default;
  Volume(Volume&&) noexcept = default;
  Volume& operator=(Volume&&) noexcept = default;
  Volume(const Volume&) = delete;
  Volume& operator=(const Volume&) = delete;
  ~Volume() = default;

  // Copies one frame (layout().bytes() bytes, rows packed) in as the newest,
  // reordered into strips for a Strips volume.
  void push(const std::uint8_t* pixels);

  [[nodiscard]] const PlaneLayout& layout() const { return layout_; }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  [[nodiscard]] std::size_t size() const;                         // frames held
  [[nodiscard]] std::uint64_t pushed() const { return pushed_; }  // frames ever pushed
  [[nodiscard]] VoxelOrder order() const { return strip_width_ == 0 ? VoxelOrder::Rows : order_; }

  // Frame t (time order) copied out in row order (layout().bytes() bytes):
  // what a consumer of rows reads whatever the volume's order. False when t >= size().
  bool copy_rows_at(std::size_t t, std::uint8_t* out) const;

  // The frames in their stored order (rows only when order() is Rows).
  // nullptr when `age` >= size().
  [[nodiscard]] const std::uint8_t* frame_by_age(std::size_t age) const;
  // nullptr when frame `index` was not pushed yet or was overwritten.
  [[nodiscard]] const std::uint8_t* frame_by_index(std::uint64_t index) const;
  // Time order: t = 0 is the oldest frame held.
  [[nodiscard]] const std::uint8_t* frame_at(std::size_t t) const;

  [[nodiscard]] VolumeView view() const;

 private:
  struct FreeDeleter {
    void operator()(std::uint8_t* p) const;
  };

  [[nodiscard]] std::size_t head_slot() const;  // slot of the oldest frame held
  [[nodiscard]] std::size_t strip_bytes() const;
  [[nodiscard]] std::size_t stored_row_bytes() const;  // from one row to the next as stored
  // copy(packed, stored, bytes) for each run of a frame that is contiguous both
  // in row order (at `packed`) and as stored (at `stored`): the whole frame
  // for Rows, one strip row for strips.
  template <class Copy>
  void for_each_piece(Copy&& copy) const;

  PlaneLayout layout_;
  std::size_t capacity_ = 0;
  std::size_t frame_bytes_ = 0;
  std::size_t pitch_ = 0;  // bytes from one slot to the next (frame_bytes_ + padding)
  int strip_width_ = 0;    // 0: rows
  VoxelOrder order_ = VoxelOrder::Rows;
  std::uint64_t pushed_ = 0;
  std::unique_ptr<std::uint8_t, FreeDeleter> storage_;
  std::vector<const std::uint8_t*> slot_table_;  // 2 * capacity entries: slot (k mod capacity)
};

}  // namespace stfx
