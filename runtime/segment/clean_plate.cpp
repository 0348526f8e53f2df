#include "segment/clean_plate.h"

#include <array>
#include <string>

namespace stfx {
namespace {

constexpr std::uint8_t kObject = 128;

// The ((n - 1) / 2)-th smallest of the counted values (n > 0).
std::uint8_t lower_median(const std::array<std::uint32_t, 256>& counts, std::uint32_t n) {
  const std::uint32_t rank = (n - 1) / 2;
  std::uint32_t seen = 0;
  for (int value = 0; value < 256; ++value) {
    seen += counts[static_cast<std::size_t>(value)];
    if (seen > rank) return static_cast<std::uint8_t>(value);
  }
  return 255;
}

}  // namespace

Result<CleanPlateStats> clean_plate(const VolumeView& volume, std::span<const std::uint8_t> mask, Image& out,
                                    int threads) {
  const auto pixels = static_cast<std::size_t>(volume.width) * static_cast<std::size_t>(volume.height);
  if (!mask.empty() && mask.size() != pixels * static_cast<std::size_t>(volume.depth)) {
    return bad_input("clean plate: the mask has " + std::to_string(mask.size()) + " bytes, the volume " +
                     std::to_string(volume.width) + "x" + std::to_string(volume.height) + "x" +
                     std::to_string(volume.depth) + " needs " +
                     std::to_string(pixels * static_cast<std::size_t>(volume.depth)));
  }
  out.allocate({volume.width, volume.height, volume.channels});
  if (volume.depth < 1) return bad_input("clean plate: the volume has no frames");
  const int channels = volume.channels;
  std::size_t never_free = 0;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1) reduction(+ : never_free)
  for (int y = 0; y < volume.height; ++y) {
    std::uint8_t* row = out.row(y);
    for (int x = 0; x < volume.width; ++x) {
      const std::size_t offset = volume.voxel_offset(x, y);
      const std::size_t pixel = static_cast<std::size_t>(y) * volume.width + x;
      // The free frames, or every frame when the object never leaves.
      std::uint32_t free = 0;
      for (int t = 0; t < volume.depth && !mask.empty(); ++t) {
        free += mask[static_cast<std::size_t>(t) * pixels + pixel] < kObject ? 1 : 0;
      }
      const bool all = mask.empty() || free == 0;
      never_free += !mask.empty() && free == 0 ? 1 : 0;
      for (int c = 0; c < channels; ++c) {
        std::array<std::uint32_t, 256> counts{};
        std::uint32_t n = 0;
        for (int t = 0; t < volume.depth; ++t) {
          if (!all && mask[static_cast<std::size_t>(t) * pixels + pixel] >= kObject) continue;
          ++counts[volume.frames[t][offset + static_cast<std::size_t>(c)]];
          ++n;
        }
        row[static_cast<std::size_t>(x) * channels + c] = lower_median(counts, n);
      }
    }
  }
  return CleanPlateStats{never_free};
}

}  // namespace stfx
