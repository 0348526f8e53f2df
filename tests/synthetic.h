// Synthetic spatio-temporal volumes with known physics, for effect tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/memory_budget.h"
#include "stv/volume.h"

namespace stfx::test {

// A bright square (255) on black (0) moving along x at `speed` pixels per
// frame, its left edge at x0 + speed * t, rows [y0, y0 + side). Horizontal
// edges are exact area coverage, so sub-pixel positions are physical.
inline Volume moving_square(int width, int height, int frames, double x0, double speed, int side, int y0,
                            int channels = 1) {
  MemoryBudget budget(std::uint64_t{1} << 34);
  Volume volume =
      std::move(Volume::create({width, height, channels}, static_cast<std::size_t>(frames), budget, "square").value());
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(width) * height * channels);
  for (int t = 0; t < frames; ++t) {
    std::fill(frame.begin(), frame.end(), std::uint8_t{0});
    const double left = x0 + speed * t;
    const double right = left + side;
    for (int x = 0; x < width; ++x) {
      const double coverage = std::max(0.0, std::min<double>(x + 1, right) - std::max<double>(x, left));
      const auto value = static_cast<std::uint8_t>(std::lround(255.0 * std::min(1.0, coverage)));
      for (int y = y0; y < y0 + side && y < height; ++y) {
        for (int c = 0; c < channels; ++c) frame[(static_cast<std::size_t>(y) * width + x) * channels + c] = value;
      }
    }
    volume.push(frame.data());
  }
  return volume;
}

// A volume whose voxels encode their own coordinates: value = (x + 3y + 7t) mod 256
// in channel 0 (other channels offset by 50 each).
inline Volume coordinate_volume(int width, int height, int frames, int channels = 1) {
  MemoryBudget budget(std::uint64_t{1} << 34);
  Volume volume =
      std::move(Volume::create({width, height, channels}, static_cast<std::size_t>(frames), budget, "coords").value());
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(width) * height * channels);
  for (int t = 0; t < frames; ++t) {
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        for (int c = 0; c < channels; ++c) {
          frame[(static_cast<std::size_t>(y) * width + x) * channels + c] =
              static_cast<std::uint8_t>((x + 3 * y + 7 * t + 50 * c) % 256);
        }
      }
    }
    volume.push(frame.data());
  }
  return volume;
}

// Intensity-weighted centroid along x of an 8-bit grey image (rows packed);
// NaN when it is all black.
inline double centroid_x(const std::uint8_t* pixels, int width, int height) {
  double sum = 0;
  double weighted = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double v = pixels[static_cast<std::size_t>(y) * width + x];
      sum += v;
      weighted += v * (x + 0.5);
    }
  }
  return sum > 0 ? weighted / sum : std::nan("");
}

// Least-squares slope of ys against 0, 1, 2, ...
inline double slope(const std::vector<double>& ys) {
  const double n = static_cast<double>(ys.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < ys.size(); ++k) {
    const double x = static_cast<double>(k);
    sx += x;
    sy += ys[k];
    sxx += x * x;
    sxy += x * ys[k];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace stfx::test
