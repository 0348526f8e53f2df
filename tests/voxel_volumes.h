// Synthetic volumes for the volume-view tests (software caster, GLES, the
// VolumePro-style board): a voxel function and a volume filled from it.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "core/memory_budget.h"
#include "stv/frame.h"
#include "stv/volume.h"
#include "view/view.h"

namespace stfx::test {

using VoxelFn = std::function<std::uint8_t(int x, int y, int t, int c)>;

// A W x H x N volume of `channels` channels, voxel (x, y, t) channel c = f(x, y, t, c).
inline Volume make_volume(int w, int h, int n, int channels, const VoxelFn& f) {
  MemoryBudget budget(std::uint64_t{1} << 32);
  Volume volume = std::move(Volume::create({w, h, channels}, static_cast<std::size_t>(n), budget, "test").value());
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(w) * h * channels);
  for (int t = 0; t < n; ++t) {
    std::size_t k = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < channels; ++c) frame[k++] = f(x, y, t, c);
    volume.push(frame.data());
  }
  return volume;
}

// Deterministic white noise: a hash of the coordinates.
inline std::uint8_t noise(int x, int y, int t, int c) {
  auto v = static_cast<std::uint32_t>(x) * 73856093u ^ static_cast<std::uint32_t>(y) * 19349663u ^
           static_cast<std::uint32_t>(t) * 83492791u ^ static_cast<std::uint32_t>(c) * 2654435761u;
  v ^= v >> 13;
  v *= 0x5bd1e995u;
  v ^= v >> 15;
  return static_cast<std::uint8_t>(v & 255u);
}

// The oracle of the default orthographic MIP / MinIP: every pixel of
// `image` (RGB) is the column (x, y, *) of `volume` reduced by `reduce` from
// `start`, per channel or on the luminance, rounded.
template <class Reduce>
void expect_column_reduction(const Volume& volume, const Image& image, bool per_channel, Reduce reduce, float start) {
  const PlaneLayout& l = volume.layout();
  ASSERT_EQ(image.layout.width, l.width);
  ASSERT_EQ(image.layout.height, l.height);
  for (int y = 0; y < l.height; ++y) {
    for (int x = 0; x < l.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        float best = start;
        for (std::size_t t = 0; t < volume.size(); ++t) {
          const std::uint8_t* voxel = volume.frame_at(t) + l.row_bytes() * y + static_cast<std::size_t>(x) * l.channels;
          best = reduce(best, per_channel ? static_cast<float>(voxel[c]) : voxel_luminance(voxel, l.channels));
        }
        ASSERT_EQ(image.row(y)[3 * x + c], static_cast<std::uint8_t>(std::lround(best))) << x << "," << y << " c" << c;
      }
    }
  }
}

}  // namespace stfx::test
