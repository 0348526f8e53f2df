// The ray caster's four-sample kernels (backends/software/ray_four-inl.h) on
// every Highway target this CPU runs: four interior samples at once are the
// scalar sample bit for bit, never pass their voxels, and so the voxel bound
// that lets MIP / MinIP pass over fours unblended is exact. Built with
// -ffp-contract=off, as the march is (tests/CMakeLists.txt).
#include <algorithm>
#include <cstdint>
#include <random>
#include <string>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "ray_four_test.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
// foreach_target.h re-includes this file once per target, before highway.h.
#include <gtest/gtest.h>
#include <hwy/highway.h>

#include "sampling/resampler.h"
#include "software/ray_four-inl.h"
#include "software/ray_sampling.h"
#include "voxel_volumes.h"

HWY_BEFORE_NAMESPACE();
namespace stfx::ray::HWY_NAMESPACE {

void FourSamplesMatchTheScalarOnes() {
  // Grey 64^3 noise; four cells at random interior positions.
  const Volume volume = test::make_volume(64, 64, 64, 1, [](int x, int y, int t, int) {
    return static_cast<std::uint8_t>((x * 73 + y * 151 + t * 37 + x * y * t) % 256);
  });
  const VolumeView view = volume.view();
  Grid grid{
      view.frames, view.row_bytes, 1, 64, 64, 64, even_pitch(view.frames, view.row_bytes, view.height, view.depth)};
  std::mt19937 random(3);
  std::uniform_real_distribution<float> position(0, 62.999f);
  for (const bool pitched : {true, false}) {
    if (!pitched) grid.pitch = 0;  // the frame-table path
    for (int trial = 0; trial < 20000; ++trial) {
      Track track;
      for (std::size_t a = 0; a < 3; ++a) {
        track.base[a] = position(random);
        track.delta[a] = 0;
      }
      track.delta[trial % 3] = 1e-4f * static_cast<float>(trial % 7);
      const FourCells cells = four_cells(track, 0);
      const FourPairs pairs = load_four(grid, cells);
      const Floats4 lums = blend_four(pairs, cells);
      int most = 0, least = 255;
      for (int i = 0; i < 16; ++i) {
        most = std::max({most, int{pairs.y0[i]}, int{pairs.y1[i]}});
        least = std::min({least, int{pairs.y0[i]}, int{pairs.y1[i]}});
      }
      for (int lane = 0; lane < 4; ++lane) {
        ASSERT_LE(lums[lane], static_cast<float>(most));
        ASSERT_GE(lums[lane], static_cast<float>(least));
        // The pairs are the cells' voxels: each lane is the scalar sample.
        const Cell cell{cells.x[lane],     cells.y[lane],  cells.t[lane],  cells.x[lane] + 1, cells.y[lane] + 1,
                        cells.t[lane] + 1, cells.fx[lane], cells.fy[lane], cells.ft[lane]};
        ASSERT_EQ(lums[lane], sample_grey_interior(grid, cell));
      }
      EXPECT_TRUE(all_within<true>(pairs, most));
      EXPECT_FALSE(all_within<true>(pairs, most - 1));
      EXPECT_TRUE(all_within<false>(pairs, least));
      EXPECT_FALSE(all_within<false>(pairs, least + 1));
    }
  }
  FourPairs any{};
  EXPECT_FALSE(all_within<true>(any, -1));  // nothing seen yet: no bound
  EXPECT_FALSE(all_within<false>(any, 256));
}

}  // namespace stfx::ray::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace stfx::ray {
namespace {

HWY_EXPORT(FourSamplesMatchTheScalarOnes);

TEST(RaySampling, ASampleNeverPassesItsVoxelsSoTheBoundIsExactOnEveryTarget) {
  // The pin is Highway's own, shared by every dispatched function.
  const std::vector<std::string> targets = portable_kernel_targets();
  ASSERT_FALSE(targets.empty());
  for (const std::string& target : targets) {
    SCOPED_TRACE(target);
    use_portable_kernel_target(target);
    ASSERT_EQ(portable_kernel_target(), target);
    HWY_DYNAMIC_DISPATCH(FourSamplesMatchTheScalarOnes)();
  }
  use_portable_kernel_target("");
}

}  // namespace
}  // namespace stfx::ray
#endif  // HWY_ONCE
