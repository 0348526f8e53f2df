#include "stv/volume.h"

#include <sys/mman.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "core/checked.h"

namespace stfx {

namespace {
constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kCacheLine = 64;
// Below this, huge-page alignment would cost more than the 1 % we allow.
constexpr std::size_t kHugePageThreshold = std::size_t{256} << 20;
// Frames of large volumes are spaced so that consecutive frames do not start
// at the same offset modulo 4 KiB: with huge pages a frame size that is a
// multiple of 4 KiB (1280x720x3 is) puts the same pixel of every frame into
// the same cache sets, and an oblique plane, which reads that pixel's
// neighbourhood in dozens of frames at once, then thrashes a few sets. The
// slot pitch is made an odd number of cache lines modulo 4 KiB instead.
constexpr std::size_t kPadFromFrameBytes = std::size_t{512} << 10;

std::size_t slot_pitch(std::size_t frame_bytes) {
  if (frame_bytes < kPadFromFrameBytes) return frame_bytes;
  constexpr std::size_t kTarget = 17 * kCacheLine;  // residue modulo 4096
  const std::size_t residue = frame_bytes % 4096;
  return frame_bytes + (4096 + kTarget - residue) % 4096;
}

}  // namespace

std::size_t even_frame_pitch(const std::uint8_t* const* frames, int depth) {
  if (depth < 2) return 0;
  const auto address = [&](int t) { return reinterpret_cast<std::uintptr_t>(frames[t]); };
  if (address(1) <= address(0)) return 0;
  const std::uintptr_t pitch = address(1) - address(0);
  for (int t = 2; t < depth; ++t) {
    if (address(t) != address(0) + static_cast<std::uintptr_t>(t) * pitch) return 0;
  }
  return pitch;
}

void Volume::FreeDeleter::operator()(std::uint8_t* p) const {
  std::free(p);
}

std::optional<std::uint64_t> Volume::bytes_needed(PlaneLayout layout, std::uint64_t capacity) {
  if (layout.width <= 0 || layout.height <= 0 || layout.channels <= 0) return std::nullopt;
  if (layout.sample_bytes <= 0) return std::nullopt;
  const auto frame =
      checked_product(static_cast<std::uint64_t>(layout.width), layout.height, layout.channels, layout.sample_bytes);
  if (!frame || *frame > (std::uint64_t{1} << 40)) return std::nullopt;
  auto frames = checked_mul(slot_pitch(static_cast<std::size_t>(*frame)), capacity);
  if (!frames) return std::nullopt;
  return checked_add(*frames, kTailPadding);
}

int Volume::strip_width_for(int width, VoxelOrder order) {
  if (order == VoxelOrder::Rows) return 0;
  const int widest = order == VoxelOrder::NarrowStrips ? 16 : 64;
  for (const int strip : {64, 32, 16}) {
    if (strip <= widest && width > strip && width % strip == 0) return strip;
  }
  return 0;
}

Result<Volume> Volume::create(PlaneLayout layout, std::size_t capacity, MemoryBudget& budget, std::string_view what,
                              VoxelOrder order) {
  if (capacity == 0) return bad_input(std::string(what) + ": no frames");
  if (layout.sample_bytes != 1) {
    // The layout carries the pixel type; the kernels exist for 8 bit only so far.
    return bad_input(std::string(what) + ": " + std::to_string(8 * layout.sample_bytes) +
                     "-bit samples are not supported yet (8-bit only)");
  }
  const auto needed = bytes_needed(layout, capacity);
  if (!needed) {
    return bad_input(std::string(what) + ": size " + std::to_string(layout.width) + "x" +
                     std::to_string(layout.height) + "x" + std::to_string(layout.channels) + " x " +
                     std::to_string(capacity) + " frames overflows");
  }
  STFX_TRY(budget.reserve(*needed, what));

  std::size_t bytes = *needed;
  std::size_t alignment = kCacheLine;
  if (bytes >= kHugePageThreshold) alignment = kHugePage;
  const std::size_t rounded = (bytes + alignment - 1) / alignment * alignment;
  auto* raw = static_cast<std::uint8_t*>(std::aligned_alloc(alignment, rounded));
  if (raw == nullptr) return internal_error(std::string(what) + ": cannot allocate " + human_bytes(rounded));
  if (alignment == kHugePage) {
    // Oblique sampling planes jump between frames every few pixels: huge pages
    // keep those jumps from missing the TLB. Advisory only.
    (void)::madvise(raw, rounded, MADV_HUGEPAGE);
  }
  std::memset(raw + bytes - kTailPadding, 0, kTailPadding);

  Volume volume;
  volume.layout_ = layout;
  volume.capacity_ = capacity;
  volume.frame_bytes_ = layout.bytes();
  volume.pitch_ = slot_pitch(volume.frame_bytes_);
  volume.strip_width_ = strip_width_for(layout.width, order);
  volume.order_ = order;
  volume.storage_.reset(raw);
  volume.slot_table_.resize(2 * capacity);
  for (std::size_t k = 0; k < 2 * capacity; ++k) {
    volume.slot_table_[k] = raw + (k % capacity) * volume.pitch_;
  }
  return volume;
}

std::size_t Volume::size() const {
  return pushed_ < capacity_ ? static_cast<std::size_t>(pushed_) : capacity_;
}

std::size_t Volume::head_slot() const {
  return pushed_ < capacity_ ? 0 : static_cast<std::size_t>(pushed_ % capacity_);
}

std::size_t Volume::strip_bytes() const {
  return strip_width_ == 0 ? 0 : stored_row_bytes() * static_cast<std::size_t>(layout_.height);
}

std::size_t Volume::stored_row_bytes() const {
  return strip_width_ == 0 ? layout_.row_bytes()
                           : static_cast<std::size_t>(strip_width_) * static_cast<std::size_t>(layout_.channels);
}

template <class Copy>
void Volume::for_each_piece(Copy&& copy) const {
  if (strip_width_ == 0) {
    copy(0, 0, frame_bytes_);
    return;
  }
  const std::size_t row = layout_.row_bytes();
  const std::size_t piece = stored_row_bytes();
  std::size_t stored = 0;
  for (std::size_t x = 0; x < row; x += piece) {
    for (int y = 0; y < layout_.height; ++y, stored += piece)
      copy(static_cast<std::size_t>(y) * row + x, stored, piece);
  }
}

void Volume::push(const std::uint8_t* pixels) {
  std::uint8_t* slot = storage_.get() + static_cast<std::size_t>(pushed_ % capacity_) * pitch_;
  for_each_piece([&](std::size_t packed, std::size_t stored, std::size_t bytes) {
    std::memcpy(slot + stored, pixels + packed, bytes);
  });
  ++pushed_;
}

bool Volume::copy_rows_at(std::size_t t, std::uint8_t* out) const {
  const std::uint8_t* frame = frame_at(t);
  if (frame == nullptr) return false;
  for_each_piece([&](std::size_t packed, std::size_t stored, std::size_t bytes) {
    std::memcpy(out + packed, frame + stored, bytes);
  });
  return true;
}

const std::uint8_t* Volume::frame_at(std::size_t t) const {
  if (t >= size()) return nullptr;
  return slot_table_[head_slot() + t];
}

const std::uint8_t* Volume::frame_by_age(std::size_t age) const {
  const std::size_t held = size();
  if (age >= held) return nullptr;
  return frame_at(held - 1 - age);
}

const std::uint8_t* Volume::frame_by_index(std::uint64_t index) const {
  if (index >= pushed_ || pushed_ - index > size()) return nullptr;
  return storage_.get() + static_cast<std::size_t>(index % capacity_) * pitch_;
}

VolumeView Volume::view() const {
  VolumeView v;
  v.width = layout_.width;
  v.height = layout_.height;
  v.channels = layout_.channels;
  v.row_bytes = stored_row_bytes();
  v.depth = static_cast<int>(size());
  v.frames = slot_table_.empty() ? nullptr : slot_table_.data() + head_slot();
  v.strip_width = strip_width_;
  v.strip_bytes = strip_bytes();
  return v;
}

}  // namespace stfx
