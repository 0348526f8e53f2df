// The ray caster's empty-space machinery against brute force
// (backends/software/ray_bricks.h, ray_sampling.h, BrickMap): a jump leaves
// a cube of bricks exactly at its first sample outside (a jump past it would
// skip samples of walked bricks), the cube ranges and distances of the brick
// map. The four-sample kernels are tested in ray_four_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "software/ray_bricks.h"
#include "software/ray_caster.h"
#include "software/ray_sampling.h"
#include "voxel_volumes.h"

namespace stfx {
namespace {

using ray::CubeWalk;
using ray::Track;

int column_of(const Track& track, int axis, int k) {
  return static_cast<int>(track.at(axis, k)) >> BrickMap::kShift;
}

bool inside(const Track& track, int k, const int (&column)[3], int r) {
  for (int a = 0; a < 3; ++a) {
    if (track.delta[static_cast<std::size_t>(a)] == 0) continue;
    const int c = column_of(track, a, k);
    if (c < column[a] - r || c > column[a] + r) return false;
  }
  return true;
}

TEST(CubeWalk, ExactExitIsTheFirstSampleOutsideTheCube) {
  std::mt19937 random(7);
  std::uniform_real_distribution<float> unit(0, 1);
  constexpr float kSide = 300;  // positions stay in [0, kSide): an interior run of a 301^3 volume
  int checked = 0;
  for (int ray = 0; ray < 4000; ++ray) {
    Track track;
    int end = 0;
    const int kind = ray % 5;
    for (std::size_t a = 0; a < 3; ++a) {
      track.base[a] = unit(random) * kSide;
      // Steady, slow, almost parallel to the faces, or still.
      float d = (unit(random) - 0.5f) * 2;
      if (kind == 1 && a == 0) d *= 1e-3f;
      if (kind == 2 && a == 1) d = 0;
      if (kind == 3) d *= 0.1f;
      track.delta[a] = d;
    }
    if (kind == 4) {
      // Just short of a face and so slow that many samples share a float
      // position: the estimate from the face is off by many samples, both ways.
      const float face = 16.0f * static_cast<float>(1 + ray % 17);
      const bool up = ray % 2 == 0;
      track.base[0] = face + (up ? -1 : 1) * unit(random) * 2e-3f;
      track.delta[0] = (up ? 1 : -1) * (1e-6f + unit(random) * 4e-6f);
    }
    // The run: samples from 0 while every position stays inside the volume.
    while (end < 4000) {
      bool ok = true;
      for (int a = 0; a < 3; ++a) {
        const float p = track.at(a, end);
        ok = ok && p >= 0 && p < kSide;
      }
      if (!ok) break;
      ++end;
    }
    if (end < 6) continue;
    const CubeWalk walk(track);
    for (int trial = 0; trial < 4; ++trial) {
      const int k = std::uniform_int_distribution<int>(0, end - 5)(random);
      const int column[3] = {column_of(track, 0, k), column_of(track, 1, k), column_of(track, 2, k)};
      const int r = trial % (BrickMap::kCubeRadii + 1);
      const int exit = walk.exact_exit(k, end, column, r);
      ASSERT_GT(exit, k);
      ASSERT_LE(exit, end);
      for (int s = k; s < exit; ++s) ASSERT_TRUE(inside(track, s, column, r)) << "ray " << ray << " sample " << s;
      if (exit < end) {
        ASSERT_FALSE(inside(track, exit, column, r)) << "ray " << ray << ": exit " << exit << " too early";
      }
      EXPECT_GE(walk.rough_exit(k, end, column, r), k + 4);
      ++checked;
    }
  }
  EXPECT_GT(checked, 10000);
}

TEST(BrickMap, CubeRangesAndDistancesAreTheBruteForceOnes) {
  // 7 x 5 x 4 bricks of noise with empty regions.
  const Volume volume = test::make_volume(7 * 16 - 3, 5 * 16, 4 * 16 + 5, 1, [](int x, int y, int t, int) {
    return static_cast<std::uint8_t>((x / 20 + y / 30 + t / 25) % 3 == 0 ? 0 : (x * 7 + y * 13 + t * 29) % 256);
  });
  const BrickMap map(volume.view(), 2);
  const int nx = map.count_x(), ny = map.count_y(), nt = map.count_t();
  ASSERT_EQ(nx * ny * nt, static_cast<int>(map.size()));
  const auto index = [&](int x, int y, int t) { return (t * ny + y) * nx + x; };
  std::vector<std::uint8_t> marked(map.size());
  for (std::size_t b = 0; b < marked.size(); ++b) marked[b] = map.max(static_cast<int>(b)) < 1 ? 1 : 0;
  marked[3] = 1;
  const std::vector<int> distance = map.chessboard_distance(marked, 99);
  for (int t = 0; t < nt; ++t) {
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        const int b = index(x, y, t);
        int nearest = 99;
        for (int w = 0; w < nt; ++w) {
          for (int v = 0; v < ny; ++v) {
            for (int u = 0; u < nx; ++u) {
              if (marked[static_cast<std::size_t>(index(u, v, w))] == 0) continue;
              nearest = std::min(nearest, std::max({std::abs(u - x), std::abs(v - y), std::abs(w - t)}));
            }
          }
        }
        EXPECT_EQ(distance[static_cast<std::size_t>(b)], nearest) << x << "," << y << "," << t;
        for (int r = 1; r <= BrickMap::kCubeRadii; ++r) {
          float lo = 1e9f, hi = -1e9f;
          for (int w = std::max(0, t - r); w <= std::min(nt - 1, t + r); ++w) {
            for (int v = std::max(0, y - r); v <= std::min(ny - 1, y + r); ++v) {
              for (int u = std::max(0, x - r); u <= std::min(nx - 1, x + r); ++u) {
                lo = std::min(lo, map.min(index(u, v, w)));
                hi = std::max(hi, map.max(index(u, v, w)));
              }
            }
          }
          EXPECT_EQ(map.cube_min(r, b), lo);
          EXPECT_EQ(map.cube_max(r, b), hi);
        }
      }
    }
  }
}

}  // namespace
}  // namespace stfx
