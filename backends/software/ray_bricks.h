// Where a ray's interior run leaves a brick, or a block of 2x2x2 bricks
// (backends/software/ray_caster.cpp): the march jumps over skipped ones in
// one step, to the first sample beyond, with the three axes' faces solved
// side by side as one vector. Internal to the software backend.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "software/ray_caster.h"
#include "software/ray_sampling.h"

namespace stfx::ray {

// A ray's positions as vectors, lane a for axis a (lane 3 never leaves its
// column), and what locating its brick faces needs.
struct BrickFaces {
  Floats4 base{};
  Floats4 delta{};
  Floats4 inverse{};  // 1 / delta, 0 where delta is 0
  Ints4 moving{};     // -1 where delta is not 0
  Ints4 ahead{};      // 1 where delta > 0: the face ahead is the column's far one
};

inline BrickFaces brick_faces(const Track& track) {
  BrickFaces f;
  for (int a = 0; a < 3; ++a) {
    const float d = track.delta[static_cast<std::size_t>(a)];
    f.base[a] = track.base[static_cast<std::size_t>(a)];
    f.delta[a] = d;
    f.inverse[a] = d != 0 ? 1 / d : 0;
    f.moving[a] = d != 0 ? -1 : 0;
    f.ahead[a] = d > 0 ? 1 : 0;
  }
  return f;
}

// Blocks of 2x2x2 bricks: where all are skipped statically, or a mode's
// skip test passes the block's range, the march leaves the block in one
// jump (empty space is mostly whole blocks).
struct BrickBlocks {
  std::vector<std::uint8_t> static_skip;  // 1: all its bricks are skipped statically
  std::vector<float> min;                 // the blocks' luminance ranges (their bricks')
  std::vector<float> max;
  int count_x = 0;
  int count_y = 0;

  BrickBlocks() = default;
  // brick_skip: per brick, 1 where it is skipped statically.
  BrickBlocks(const BrickMap& bricks, const std::vector<std::uint8_t>& brick_skip)
      : count_x((bricks.count_x() + 1) / 2), count_y((bricks.count_y() + 1) / 2) {
    const std::size_t blocks = static_cast<std::size_t>(count_x) * count_y * ((bricks.count_t() + 1) / 2);
    static_skip.assign(blocks, 1);
    min.assign(blocks, 256);
    max.assign(blocks, -1);
    for (int t = 0; t < bricks.count_t(); ++t) {
      for (int y = 0; y < bricks.count_y(); ++y) {
        for (int x = 0; x < bricks.count_x(); ++x) {
          const std::size_t block = (static_cast<std::size_t>(t / 2) * count_y + y / 2) * count_x + x / 2;
          const int brick = (t * bricks.count_y() + y) * bricks.count_x() + x;
          if (brick_skip[static_cast<std::size_t>(brick)] == 0) static_skip[block] = 0;
          min[block] = std::min(min[block], bricks.min(brick));
          max[block] = std::max(max[block], bricks.max(brick));
        }
      }
    }
  }

  // The block of brick columns >> 1 (lanes x, y, t).
  [[nodiscard]] std::size_t index(Ints4 block) const {
    const auto x = static_cast<std::size_t>(block[0]);
    const auto y = static_cast<std::size_t>(block[1]);
    const auto t = static_cast<std::size_t>(block[2]);
    return (t * static_cast<std::size_t>(count_y) + y) * static_cast<std::size_t>(count_x) + x;
  }
};

// The columns of sample(s) `k` on the four lanes, in cells >> kShift (bricks:
// BrickMap::kShift): Track::at's operations in its order, so the positions
// are the samples' own; in the interior run they are >= 0, so truncation is
// the cell's near corner.
template <int kShift = BrickMap::kShift>
[[gnu::always_inline]] inline Ints4 brick_columns(const BrickFaces& f, Ints4 k) {
  const Floats4 position = f.base + __builtin_convertvector(k, Floats4) * f.delta;
  return __builtin_convertvector(position, Ints4) >> kShift;
}

// The first sample after k not in k's columns (`column`, in cells >> kShift),
// or `end`, for samples [k, end) of an interior run. Per axis an estimate of
// the last sample before the column's face, corrected against the exact
// positions (positions are monotonic in k, so a column's samples are one
// interval: a sample or two).
template <int kShift>
[[gnu::always_inline]] inline int column_end(const BrickFaces& f, Ints4 column, int k, int end) {
  const Floats4 face = __builtin_convertvector((column + f.ahead) << kShift, Floats4);
  Floats4 estimate = (face - f.base) * f.inverse;
  const auto first = static_cast<float>(k);
  const auto final = static_cast<float>(end - 1);
  estimate = f.moving != 0 ? estimate : Floats4{} + final;
  estimate = estimate < first ? Floats4{} + first : estimate;
  estimate = estimate > final ? Floats4{} + final : estimate;  // NaN-free: the bounds replace it
  // Between k and end - 1, both whole: truncation stays between them.
  Ints4 last = __builtin_convertvector(estimate, Ints4);
  for (;;) {
    const Ints4 forward = (last + 1 < end) & (brick_columns<kShift>(f, last + 1) == column);
    const Ints4 backward = brick_columns<kShift>(f, last) != column;
    if (lane_bits(forward | backward) == 0) break;
    last = last - forward + backward;  // a true lane is -1
  }
  const Ints4 swapped = __builtin_shufflevector(last, last, 2, 3, 0, 1);
  const Ints4 half = last < swapped ? last : swapped;
  return std::min(half[0], half[1]) + 1;
}

}  // namespace stfx::ray
