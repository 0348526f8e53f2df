#include "software/ray_caster.h"

#include <omp.h>

#include <algorithm>
#include <cstddef>

namespace stfx {

BrickMap::BrickMap(const VolumeView& volume, int threads)
    : nx_((volume.width + kSize - 1) >> kShift),
      ny_((volume.height + kSize - 1) >> kShift),
      nt_((volume.depth + kSize - 1) >> kShift) {
  const std::size_t count =
      static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) * static_cast<std::size_t>(nt_);
  min_.assign(count, 0);
  max_.assign(count, 0);
  const std::size_t ch = static_cast<std::size_t>(volume.channels);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads > 0 ? threads : std::max(1, omp_get_max_threads()))
  for (int b = 0; b < static_cast<int>(count); ++b) {
    const int bx = b % nx_;
    const int by = (b / nx_) % ny_;
    const int bt = b / (nx_ * ny_);
    float lo = 256;
    float hi = -1;
    const int x_end = std::min(bx * kSize + kSize, volume.width - 1);
    const int y_end = std::min(by * kSize + kSize, volume.height - 1);
    const int t_end = std::min(bt * kSize + kSize, volume.depth - 1);
    for (int t = bt * kSize; t <= t_end; ++t) {
      for (int y = by * kSize; y <= y_end; ++y) {
        const std::uint8_t* row = volume.frames[t] + static_cast<std::size_t>(y) * volume.row_bytes;
        for (int x = bx * kSize; x <= x_end; ++x) {
          const float lum = voxel_luminance(row + static_cast<std::size_t>(x) * ch, volume.channels);
          lo = std::min(lo, lum);
          hi = std::max(hi, lum);
        }
      }
    }
    min_[static_cast<std::size_t>(b)] = lo;
    max_[static_cast<std::size_t>(b)] = hi;
  }
  for (int r = 1; r <= kCubeRadii; ++r) {
    cube_min_[r - 1] = cube_filter(min_, r, false);
    cube_max_[r - 1] = cube_filter(max_, r, true);
  }
}

std::vector<float> BrickMap::cube_filter(const std::vector<float>& values, int r, bool take_max) const {
  // Separable: along x, then y, then t, each a window of 2 r + 1 clipped to the map.
  std::vector<float> from = values;
  std::vector<float> to(values.size());
  const int counts[3] = {nx_, ny_, nt_};
  const std::ptrdiff_t strides[3] = {1, nx_, static_cast<std::ptrdiff_t>(nx_) * ny_};
  for (int axis = 0; axis < 3; ++axis) {
    for (std::size_t b = 0; b < values.size(); ++b) {
      const int at = static_cast<int>(static_cast<std::ptrdiff_t>(b) / strides[axis] % counts[axis]);
      float best = from[b];
      for (int d = std::max(-r, -at); d <= std::min(r, counts[axis] - 1 - at); ++d) {
        const float v = from[static_cast<std::size_t>(static_cast<std::ptrdiff_t>(b) + d * strides[axis])];
        best = take_max ? std::max(best, v) : std::min(best, v);
      }
      to[b] = best;
    }
    std::swap(from, to);
  }
  return from;
}

std::vector<int> BrickMap::chessboard_distance(const std::vector<std::uint8_t>& marked, int cap) const {
  // Two raster passes, each taking the 13 of the 26 neighbours it has passed.
  std::vector<int> distance(marked.size());
  for (std::size_t b = 0; b < marked.size(); ++b) distance[b] = marked[b] != 0 ? 0 : cap;
  const int count = static_cast<int>(distance.size());
  for (const int sign : {1, -1}) {
    for (int i = 0; i < count; ++i) {
      const int b = sign > 0 ? i : count - 1 - i;
      const int x = b % nx_, y = b / nx_ % ny_, t = b / (nx_ * ny_);
      int best = distance[static_cast<std::size_t>(b)];
      for (int dt = -1; dt <= 1; ++dt) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            if (((dt * 3 + dy) * 3 + dx) * sign >= 0) continue;  // not passed yet (or b itself)
            const int u = x + dx, v = y + dy, w = t + dt;
            if (u < 0 || v < 0 || w < 0 || u >= nx_ || v >= ny_ || w >= nt_) continue;
            const int neighbour = (w * ny_ + v) * nx_ + u;
            best = std::min(best, distance[static_cast<std::size_t>(neighbour)] + 1);
          }
        }
      }
      distance[static_cast<std::size_t>(b)] = best;
    }
  }
  return distance;
}

}  // namespace stfx
