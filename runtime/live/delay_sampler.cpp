#include "live/delay_sampler.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>

#include "live/delay_kernels.h"

namespace stfx {
namespace {

using delay::kAhead;
using delay::kPrefetchEvery;

struct DelayRowArgs {
  const std::uint8_t* const* ages = nullptr;  // age-ordered frames (LiveVolume::ages())
  int max_age = 0;                            // ages[0..max_age] exist
  delay::DelayFrames vector;                  // the same frames for blend_pixels(); slots null: none
  std::size_t row_offset = 0;                 // byte offset of this row in a frame
  int width = 0;
  int shutter = 1;  // frames averaged, >= 1
};

// Pixels per chunk: their fixed-point delays are computed in one vectorisable
// pass into a small stack array, then the gather-and-blend pass reads them.
constexpr int kChunk = 2048;

// Delays in 1/256 frames, clamped to [0, max_age] (NaN -> 0). Written as
// min/max on floats so GCC vectorises it.
inline void fixed_delays(const float* delay, float scale, float offset, int max_age, int n, std::int32_t* q) {
  const float top = static_cast<float>(max_age) * 256.0f;
  for (int i = 0; i < n; ++i) {
    float d = (delay[i] * scale + offset) * 256.0f + 0.5f;
    d = d > 0.5f ? d : 0.0f;  // also NaN
    d = d < top ? d : top;
    q[i] = static_cast<std::int32_t>(d);
  }
}

// Three RGB bytes of a and b blended with weight w/256 of b, four bytes at a
// time (the fourth lane is garbage the caller never keeps): two 16-bit lanes
// per 32-bit word, no lane overflows (255 * 256 + 128 < 65536).
inline std::uint32_t blend4(std::uint32_t a, std::uint32_t b, std::uint32_t w) {
  const std::uint32_t iw = 256 - w;
  const std::uint32_t lo = (((a & 0x00FF00FFu) * iw + (b & 0x00FF00FFu) * w + 0x00800080u) >> 8) & 0x00FF00FFu;
  const std::uint32_t hi = ((((a >> 8) & 0x00FF00FFu) * iw + ((b >> 8) & 0x00FF00FFu) * w + 0x00800080u)) & 0xFF00FF00u;
  return lo | hi;
}

inline std::uint32_t load4(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);  // may read one byte past a frame: the volume's slots are contiguous and tail-padded
  return v;
}

// The shutter: the mean of K interpolated samples at d, d + 1, ... (clamped).
void shutter_pixel(const DelayRowArgs& args, std::int32_t q, std::size_t offset, std::uint8_t* out) {
  const int f = q >> 8;
  const auto w = static_cast<std::uint32_t>(q & 255);
  std::uint32_t sum[3] = {0, 0, 0};
  for (int k = 0; k < args.shutter; ++k) {
    const int f0 = std::min(f + k, args.max_age);
    const std::uint8_t* p0 = args.ages[f0] + offset;
    const std::uint8_t* p1 = args.ages[std::min(f0 + 1, args.max_age)] + offset;
    for (int c = 0; c < 3; ++c) sum[c] += p0[c] * (256 - w) + p1[c] * w;
  }
  const auto k = static_cast<std::uint32_t>(args.shutter);
  for (int c = 0; c < 3; ++c) out[c] = static_cast<std::uint8_t>((sum[c] + 128 * k) / (256 * k));
}

// One chunk of n pixels starting at byte `offset` of the frame row.
void sample_chunk(const DelayRowArgs& args, const std::int32_t* q, int n, std::size_t offset, bool row_end,
                  std::uint8_t* out) {
  const std::uint8_t* const* ages = args.ages;
  const int max_age = args.max_age;
  if (args.shutter > 1) {
    for (int i = 0; i < n; ++i)
      shutter_pixel(args, q[i], offset + static_cast<std::size_t>(i) * 3, out + std::ptrdiff_t{3} * i);
    return;
  }
  // A vector of pixels at a time where the frames allow (the same bytes).
  const int done = args.vector.slots == nullptr ? 0 : delay::blend_pixels(args.vector, q, n, offset, out);
  q += done;
  n -= done;
  offset += std::size_t{3} * static_cast<std::size_t>(done);
  out += std::ptrdiff_t{3} * done;
  // Every pixel but the row's last stores four bytes (the fourth is rewritten by the next pixel).
  const int wide = row_end ? n - 1 : n;
  for (int i = 0; i < wide; ++i, offset += 3, out += 3) {
    if ((i & (kPrefetchEvery - 1)) == 0 && i + kAhead < n) {
      const int g = q[i + kAhead] >> 8;
      __builtin_prefetch(ages[g] + offset + std::size_t{3} * kAhead);
      __builtin_prefetch(ages[g < max_age ? g + 1 : g] + offset + std::size_t{3} * kAhead);
    }
    const int f = q[i] >> 8;
    const auto w = static_cast<std::uint32_t>(q[i] & 255);
    const std::uint32_t a = load4(ages[f] + offset);
    // w == 0 (no delay, or a whole frame): one frame only, half the reads.
    const std::uint32_t v = w == 0 ? a : blend4(a, load4(ages[f < max_age ? f + 1 : f] + offset), w);
    std::memcpy(out, &v, 4);
  }
  if (row_end && n > 0) {
    const int f = q[n - 1] >> 8;
    const auto w = static_cast<std::uint32_t>(q[n - 1] & 255);
    const std::uint32_t v = blend4(load4(ages[f] + offset), load4(ages[f < max_age ? f + 1 : f] + offset), w);
    std::memcpy(out, &v, 3);
  }
}

void sample_row(const DelayRowArgs& args, const float* delay, float scale, float offset_frames, std::uint8_t* out) {
  std::int32_t q[kChunk];
  for (int x = 0; x < args.width; x += kChunk) {
    const int n = std::min(kChunk, args.width - x);
    fixed_delays(delay + x, scale, offset_frames, args.max_age, n, q);
    sample_chunk(args, q, n, args.row_offset + static_cast<std::size_t>(x) * 3, x + n == args.width,
                 out + std::ptrdiff_t{3} * x);
  }
}

// Ages the vector blend takes (slot offsets on the stack: no allocation).
constexpr int kMaxVectorAges = 4096;

// The frames as offsets from the lowest, for delay::blend_pixels(): none
// (slots null) where there are too many or they span 2 GiB or more.
delay::DelayFrames vector_frames(const MappedFrame& frame, std::size_t frame_bytes,
                                 std::array<std::int32_t, kMaxVectorAges>& slots) {
  if (frame.ages == nullptr || frame.max_age < 0 || frame.max_age >= kMaxVectorAges) return {};
  // As integers: the frames need not share one allocation.
  const auto address = [&](int age) { return reinterpret_cast<std::uintptr_t>(frame.ages[age]); };
  std::uintptr_t low = address(0);
  std::uintptr_t high = low;
  for (int age = 0; age <= frame.max_age; ++age) {
    low = std::min(low, address(age));
    high = std::max(high, address(age));
  }
  if (high - low + frame_bytes + 4 >= (std::uintptr_t{1} << 31)) return {};
  const std::uint8_t* base = frame.ages[0] - (address(0) - low);
  for (int age = 0; age <= frame.max_age; ++age) slots[age] = static_cast<std::int32_t>(address(age) - low);
  return {base, slots.data(), frame.max_age};
}

}  // namespace

void sample_mapped_frame(const MappedFrame& frame, const float* map, float scale, float offset, int threads,
                         std::uint8_t* out) {
  DelayRowArgs args;
  args.ages = frame.ages;
  args.max_age = frame.max_age;
  args.width = frame.width;
  args.shutter = frame.shutter;
  const int height = frame.height;
  const std::size_t row_bytes = static_cast<std::size_t>(args.width) * 3;
  std::array<std::int32_t, kMaxVectorAges> slots;  // not cleared: only [0, max_age] is written and read
  args.vector = vector_frames(frame, row_bytes * static_cast<std::size_t>(height), slots);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1) firstprivate(args)
  for (int y = 0; y < height; ++y) {
    args.row_offset = static_cast<std::size_t>(y) * row_bytes;
    sample_row(args, map + static_cast<std::size_t>(y) * static_cast<std::size_t>(args.width), scale, offset,
               out + args.row_offset);
  }
}

}  // namespace stfx
