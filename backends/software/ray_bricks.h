// Where a ray leaves a cube of bricks of the brick map (backends/software/
// ray_march.cpp): the march's jumps over skipped bricks and its runs through
// walked ones. Internal to the software backend.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <glm/geometric.hpp>

#include "software/ray_caster.h"
#include "software/ray_sampling.h"
#include "view/view.h"

namespace stfx::ray {

// For the samples of an interior run [k, end) of a ray (there positions are
// >= 0, so truncation is a cell's near corner and gives its brick column).
// A cube is the bricks within r of column[] on every axis.
class CubeWalk {
 public:
  [[gnu::always_inline]] explicit CubeWalk(const Track& track) {
    for (std::size_t a = 0; a < 3; ++a) {
      const float d = track.delta[a];
      const auto lane = static_cast<int>(a);
      base_[lane] = track.base[a];
      delta_[lane] = d;
      inverse_[lane] = d != 0 ? 1 / d : 0;
      moving_[lane] = d != 0 ? -1 : 0;
      ahead_[lane] = d > 0 ? -1 : 0;
    }
  }

  // The first sample after k outside the cube, or end: every sample in
  // between lies in the cube. Positions are monotonic in k on each axis, so
  // the estimate from the cube's faces is corrected against the samples' own
  // positions (Track::at's operations, lane a for axis a, as every decision
  // of the march reads them).
  [[nodiscard]] [[gnu::always_inline]] int exact_exit(int k, int end, const int (&column)[3], int r) const {
    const Ints4 centre{column[0], column[1], column[2], 0};
    const Ints4 lo = centre - r;
    const Ints4 hi = centre + r;
    Ints4 c = estimate(k, end, lo, hi);
    const auto outside = [&](Ints4 sample) {
      const Floats4 position = base_ + __builtin_convertvector(sample, Floats4) * delta_;
      const Ints4 col = __builtin_convertvector(position, Ints4) >> BrickMap::kShift;
      return moving_ & ((col < lo) | (col > hi));
    };
    for (;;) {
      const Ints4 back = (c > k + 1) & outside(c - 1);          // the sample before is already outside
      const Ints4 forward = (c < end) & ~outside(c) & moving_;  // c itself is still inside
      if (!any_lane(back | forward)) break;
      c = c + back - forward;  // a true lane is -1
    }
    return lowest(c, end);
  }

  // About where the ray leaves the cube (the estimate, uncorrected), at least k + 4.
  [[nodiscard]] [[gnu::always_inline]] int rough_exit(int k, int end, const int (&column)[3], int r) const {
    const Ints4 centre{column[0], column[1], column[2], 0};
    return std::max(lowest(estimate(k, end, centre - r, centre + r), end), k + 4);
  }

 private:
  // Per axis, the sample index at the face ahead of columns [lo, hi],
  // truncated into [k + 1, max(end, k + 1)] (still axes: the upper bound).
  [[nodiscard]] [[gnu::always_inline]] Ints4 estimate(int k, int end, Ints4 lo, Ints4 hi) const {
    const Floats4 face = __builtin_convertvector((ahead_ != 0 ? hi + 1 : lo) << BrickMap::kShift, Floats4);
    Floats4 at = (face - base_) * inverse_;
    const auto first = static_cast<float>(k + 1);
    const auto last = static_cast<float>(std::max(end, k + 1));
    at = moving_ != 0 ? at : Floats4{} + last;
    at = at < first ? Floats4{} + first : at;
    at = at > last ? Floats4{} + last : at;  // NaN-free: the bounds replace it
    return __builtin_convertvector(at, Ints4);
  }

  // The least of the moving axes' exits and end.
  [[nodiscard]] [[gnu::always_inline]] int lowest(Ints4 exits, int end) const {
    exits = moving_ != 0 ? exits : Ints4{} + end;
    return std::min({exits[0], exits[1], exits[2], end});
  }

  // The track as vectors, lane a for axis a (lane 3 never moves).
  Floats4 base_{};
  Floats4 delta_{};
  Floats4 inverse_{};
  Ints4 moving_{};  // -1 where the ray moves along the axis
  Ints4 ahead_{};   // -1 where it moves towards higher columns
};

// For an orthographic view: per block of 4 x 4 pixels, the depth range
// (along the view, from the volume's centre) of the walked bricks whose
// projection may cover a pixel of the block, each brick's box widened by a
// voxel (float positions, clamped edge samples) and its projection by a
// pixel. A ray's samples outside its block's range lie in no walked brick,
// so the march starts and stops at the range: empty space in front of and
// behind the content costs nothing.
class ContentDepth {
 public:
  static constexpr int kBlock = 4;

  ContentDepth() = default;
  // `walked`: per brick of `bricks`, non-zero where its samples are visited.
  ContentDepth(const ViewGeometry& view, const BrickMap& bricks, const std::vector<std::uint8_t>& walked)
      : blocks_x_((view.width + kBlock - 1) / kBlock),
        blocks_y_((view.height + kBlock - 1) / kBlock),
        lo_(static_cast<std::size_t>(blocks_x_) * static_cast<std::size_t>(blocks_y_),
            std::numeric_limits<float>::infinity()),
        hi_(lo_.size(), -std::numeric_limits<float>::infinity()) {
    for (int b = 0; b < static_cast<int>(bricks.size()); ++b) {
      if (walked[static_cast<std::size_t>(b)] == 0) continue;
      const int column[3] = {b % bricks.count_x(), b / bricks.count_x() % bricks.count_y(),
                             b / (bricks.count_x() * bricks.count_y())};
      double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300, near = 1e300, far = -1e300;
      for (int corner = 0; corner < 8; ++corner) {
        glm::dvec3 p;
        for (int a = 0; a < 3; ++a) {
          p[a] =
              static_cast<double>(column[a] * BrickMap::kSize) + (((corner >> a) & 1) != 0 ? BrickMap::kSize + 1 : -1);
        }
        double px = 0, py = 0;
        view.project(p, px, py);
        x0 = std::min(x0, px);
        x1 = std::max(x1, px);
        y0 = std::min(y0, py);
        y1 = std::max(y1, py);
        const double depth = glm::dot(p - view.centre, view.forward);
        near = std::min(near, depth);
        far = std::max(far, depth);
      }
      const auto block = [](double at, int count) {
        return static_cast<int>(std::clamp(std::floor(at / kBlock), 0.0, static_cast<double>(count - 1)));
      };
      if (x1 + 1 < 0 || y1 + 1 < 0 || x0 - 1 > view.width || y0 - 1 > view.height) continue;  // off the view
      const int bx0 = block(x0 - 1, blocks_x_), bx1 = block(x1 + 1, blocks_x_);
      const int by0 = block(y0 - 1, blocks_y_), by1 = block(y1 + 1, blocks_y_);
      for (int by = by0; by <= by1; ++by) {
        for (int bx = bx0; bx <= bx1; ++bx) {
          const std::size_t at = static_cast<std::size_t>(by) * static_cast<std::size_t>(blocks_x_) + bx;
          lo_[at] = std::min(lo_[at], static_cast<float>(near) - 1.0f);
          hi_[at] = std::max(hi_[at], static_cast<float>(far) + 1.0f);
        }
      }
    }
  }

  // The range for pixel (i, j); lo > hi where no walked brick may be seen.
  void range(int i, int j, double& lo, double& hi) const {
    const std::size_t at = static_cast<std::size_t>(j / kBlock) * static_cast<std::size_t>(blocks_x_) + i / kBlock;
    lo = lo_[at];
    hi = hi_[at];
  }

 private:
  int blocks_x_ = 0;
  int blocks_y_ = 0;
  std::vector<float> lo_;
  std::vector<float> hi_;
};

}  // namespace stfx::ray
