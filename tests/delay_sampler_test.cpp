// The delay sampler (runtime/live/delay_sampler.cpp): its vector blend
// (live/delay_kernels_hwy.cpp) gives the scalar formula's bytes on every
// SIMD target this CPU runs, at every delay the clamp allows, and where a
// whole vector copies one frame.
#include "live/delay_sampler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "sampling/resampler.h"

namespace stfx {
namespace {

// Pixel p of `frames` at delay map[p] * scale + offset, as the contract in
// delay_sampler.h states it: rounded to 1/256 frame, clamped to
// [0, max_age] (NaN: 0), blended (a (256 - w) + b w + 128) >> 8.
std::vector<std::uint8_t> expected(const std::vector<const std::uint8_t*>& ages, int width, int height,
                                   const std::vector<float>& map, float scale, float offset) {
  const int max_age = static_cast<int>(ages.size()) - 1;
  std::vector<std::uint8_t> out(static_cast<std::size_t>(width) * height * 3);
  for (std::size_t p = 0; p < map.size(); ++p) {
    float d = (map[p] * scale + offset) * 256.0f + 0.5f;
    d = d > 0.5f ? d : 0.0f;
    d = std::min(d, static_cast<float>(max_age) * 256.0f);
    const auto q = static_cast<int>(d);
    const int f = q >> 8;
    const int w = q & 255;
    const std::uint8_t* a = ages[static_cast<std::size_t>(f)] + 3 * p;
    const std::uint8_t* b = ages[static_cast<std::size_t>(std::min(f + 1, max_age))] + 3 * p;
    for (int c = 0; c < 3; ++c) out[3 * p + c] = static_cast<std::uint8_t>((a[c] * (256 - w) + b[c] * w + 128) >> 8);
  }
  return out;
}

TEST(DelaySampler, EveryTargetGivesTheScalarBytes) {
  const std::vector<std::string> targets = portable_kernel_targets();
  for (const int width : {1, 7, 37, 643, 2100}) {  // partial vectors; 2100 crosses a 2048-pixel chunk
    const int height = 5;
    const int frames = 23;
    const std::size_t frame_bytes = static_cast<std::size_t>(width) * height * 3;
    // One allocation, tail-padded like a volume, the frames in ring order (ages wrap round the slots).
    std::vector<std::uint8_t> slots(frame_bytes * frames + 64);
    std::uint32_t state = 12345;
    for (auto& byte : slots) {
      state = state * 1664525u + 1013904223u;
      byte = static_cast<std::uint8_t>(state >> 24);
    }
    std::vector<const std::uint8_t*> ages(frames);
    for (int age = 0; age < frames; ++age) ages[age] = slots.data() + frame_bytes * ((7 + frames - age) % frames);
    std::vector<float> map(static_cast<std::size_t>(width) * height);
    for (std::size_t p = 0; p < map.size(); ++p) {
      state = state * 1664525u + 1013904223u;
      const float r = static_cast<float>(state >> 8) / 16777216.0f;
      // The left half of each row one whole frame back (vectors that copy one
      // frame), the rest mixed.
      if (static_cast<int>(p % static_cast<std::size_t>(width)) < width / 2) {
        map[p] = 2.0f;
        continue;
      }
      switch (p % 6) {
        case 0:
          map[p] = 0.0f;  // the newest frame, bit for bit
          break;
        case 1:
          map[p] = std::floor(r * frames);  // whole frames
          break;
        case 2:
          map[p] = std::numeric_limits<float>::quiet_NaN();
          break;
        default:
          map[p] = r * (frames + 6) - 3;  // below 0 and past the oldest: clamped
      }
    }
    const auto want = expected(ages, width, height, map, 1.0f, 0.0f);
    const auto want_scaled = expected(ages, width, height, map, 0.5f, 2.25f);
    for (const std::string& target : targets) {
      use_portable_kernel_target(target);
      for (const int threads : {1, 2}) {
        std::vector<std::uint8_t> got(frame_bytes, 0);
        sample_mapped_frame({ages.data(), frames - 1, width, height, 1}, map.data(), 1.0f, 0.0f, threads, got.data());
        ASSERT_EQ(got, want) << target << ", width " << width << ", " << threads << " threads";
        sample_mapped_frame({ages.data(), frames - 1, width, height, 1}, map.data(), 0.5f, 2.25f, threads, got.data());
        ASSERT_EQ(got, want_scaled) << target << ", width " << width << ", scaled";
      }
    }
    use_portable_kernel_target("");
  }
}

}  // namespace
}  // namespace stfx
