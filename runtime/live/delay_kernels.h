// The delay sampler's vector blend (delay_kernels_hwy.cpp), internal to
// delay_sampler.cpp: pixels at fixed-point delays q (1/256 frames, clamped
// to [0, max_age]) blended between their two nearest frames, RGB.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stfx::delay {

// Where the delay varies, a row crosses a new frame every few pixels and each
// frame lies megabytes from the next: no hardware prefetcher follows that, and
// under a hypervisor every new 4 KiB page is a nested page walk. So every 4th
// pixel (a cache line holds 21) requests the lines of the pixel kAhead
// further on. Measured on the time-map bench: 96 and 4 beat 16..48 and 1..2.
constexpr int kAhead = 96;
constexpr int kPrefetchEvery = 4;

// Frame `age` starts at base + slots[age], ages 0..max_age, every byte of
// every frame (and the 3 bytes a 32-bit word reads past a frame's last
// pixel, which the volume's tail padding or the next slot covers) within
// 2 GiB of base.
struct DelayFrames {
  const std::uint8_t* base = nullptr;
  const std::int32_t* slots = nullptr;
  int max_age = 0;
};

// Blends pixels [0, result) of a chunk of n whose first pixel is at byte
// `offset` of its row's frames, each as delay_sampler.cpp's scalar blend does
// (out = (a (256 - w) + b w + 128) >> 8 per channel, a and b the frames at
// q >> 8 and the next, clamped, w = q & 255). The rest of the chunk (fewer
// pixels than a vector) is the caller's.
int blend_pixels(const DelayFrames& frames, const std::int32_t* q, int n, std::size_t offset, std::uint8_t* out);

}  // namespace stfx::delay
