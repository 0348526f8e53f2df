#include "segment/local_plate.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace stfx {

PlateSampler::PlateSampler(const VolumeView& volume, std::span<const std::uint8_t> blocked, const CameraMotion& motion,
                           int samples, int stride)
    : volume_(volume),
      blocked_(blocked),
      motion_(&motion),
      samples_(std::clamp(samples, 1, kMostSamples)),
      stride_(std::max(1, stride)),
      from_frame_(static_cast<std::size_t>(volume.depth), identity_homography()),
      shift_(static_cast<std::size_t>(volume.depth), PixelShift{}) {}

void PlateSampler::begin_frame(int k) {
  frame_ = k;
  if (motion_->fixed()) return;
  for (int j = 0; j < volume_.depth; ++j) {
    from_frame_[static_cast<std::size_t>(j)] = motion_->between(k, j);
    shift_[static_cast<std::size_t>(j)] =
        whole_pixel_shift(from_frame_[static_cast<std::size_t>(j)], volume_.width, volume_.height);
  }
}

bool PlateSampler::sample(int x, int y, std::uint8_t* value) const {
  const int w = volume_.width;
  const int h = volume_.height;
  const int channels = volume_.channels;
  const int depth = volume_.depth;
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  std::array<std::array<std::uint8_t, kMostSamples>, kMostChannels> found_values{};
  int found = 0;
  const int reach = depth / stride_ + 1;
  for (int i = 0; i <= 2 * reach && found < samples_; ++i) {
    // k, k - s, k + s, k - 2s, ...
    const int j = frame_ + stride_ * ((i & 1) != 0 ? -(i + 1) / 2 : i / 2);
    if (j < 0 || j >= depth) continue;
    const std::optional<PixelShift>& shift = shift_[static_cast<std::size_t>(j)];
    double qx = x;
    double qy = y;
    if (shift) {
      qx = x + shift->dx;
      qy = y + shift->dy;
    } else {
      const MappedPoint q = map_point(from_frame_[static_cast<std::size_t>(j)], x, y);
      qx = q.x;
      qy = q.y;
    }
    if (!(qx >= 0 && qy >= 0 && qx <= w - 1 && qy <= h - 1)) continue;
    const int nx = static_cast<int>(std::lround(qx));
    const int ny = static_cast<int>(std::lround(qy));
    if (!blocked_.empty() &&
        blocked_[pixels * static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * w + nx] != 0) {
      continue;
    }
    const std::uint8_t* frame = volume_.frames[j];
    if (shift) {
      const std::uint8_t* voxel = frame + volume_.voxel_offset(nx, ny);
      for (int c = 0; c < channels; ++c) found_values[c][found] = voxel[c];
    } else {
      const int x0 = std::min(static_cast<int>(qx), std::max(0, w - 2));
      const int y0 = std::min(static_cast<int>(qy), std::max(0, h - 2));
      const int x1 = std::min(x0 + 1, w - 1);
      const int y1 = std::min(y0 + 1, h - 1);
      const double fx = qx - x0;
      const double fy = qy - y0;
      const std::uint8_t* a = frame + volume_.voxel_offset(x0, y0);
      const std::uint8_t* b = frame + volume_.voxel_offset(x1, y0);
      const std::uint8_t* c0 = frame + volume_.voxel_offset(x0, y1);
      const std::uint8_t* c1 = frame + volume_.voxel_offset(x1, y1);
      for (int c = 0; c < channels; ++c) {
        const double top = a[c] + (b[c] - a[c]) * fx;
        const double bottom = c0[c] + (c1[c] - c0[c]) * fx;
        found_values[c][found] = static_cast<std::uint8_t>(std::lround(top + (bottom - top) * fy));
      }
    }
    ++found;
  }
  if (found == 0) return false;
  for (int c = 0; c < channels; ++c) {
    auto& v = found_values[c];
    std::nth_element(v.begin(), v.begin() + (found - 1) / 2, v.begin() + found);
    value[c] = v[(found - 1) / 2];
  }
  return true;
}

std::size_t PlateSampler::fill(std::uint8_t* out, int threads) const {
  const int w = volume_.width;
  const int channels = volume_.channels;
  std::size_t missing = 0;
#pragma omp parallel for schedule(dynamic, 8) num_threads(std::max(1, threads)) reduction(+ : missing)
  for (int y = 0; y < volume_.height; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint8_t* value = out + (static_cast<std::size_t>(y) * w + x) * channels;
      if (sample(x, y, value)) continue;
      const std::uint8_t* own = volume_.frames[frame_] + volume_.voxel_offset(x, y);
      std::copy(own, own + channels, value);
      ++missing;
    }
  }
  return missing;
}

}  // namespace stfx
