// Volumes in strip order (VoxelOrder::Strips, NarrowStrips): the same voxels as row order,
// and the resampler's output from them identical byte for byte, for every
// interpolation, channel count and strip width, including the footprints
// that straddle two strips.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "core/memory_budget.h"
#include "geometry/plane.h"
#include "sampling/resampler.h"
#include "software/ray_caster.h"
#include "software/software_renderer.h"
#include "stv/volume.h"
#include "voxel_volumes.h"

namespace stfx {
namespace {

// `extra` more frames than it holds: a ring that has wrapped, whose frames
// are no longer evenly spaced in memory.
Volume noise_volume(int w, int h, int n, int channels, VoxelOrder order, int extra = 0) {
  MemoryBudget budget(std::uint64_t{1} << 32);
  Volume volume =
      std::move(Volume::create({w, h, channels}, static_cast<std::size_t>(n), budget, "test", order).value());
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(w) * h * channels);
  for (int t = 0; t < n + extra; ++t) {
    std::size_t k = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < channels; ++c) frame[k++] = test::noise(x, y, t, c);
    volume.push(frame.data());
  }
  return volume;
}

Image sample(const Volume& volume, const Plane& plane, int w, int h, Interpolation interp, int threads) {
  Image out;
  out.allocate({w, h, volume.layout().channels});
  SampleSettings settings;
  settings.interpolation = interp;
  settings.threads = threads;
  settings.background.fill(7);
  resample(volume.view(), plane, out, settings);
  return out;
}

TEST(VoxelOrder, StripWidthIsTheWidestThatDividesTheFrame) {
  const auto strips = [](int width) { return Volume::strip_width_for(width, VoxelOrder::Strips); };
  EXPECT_EQ(strips(1280), 64);
  EXPECT_EQ(strips(1920), 64);
  EXPECT_EQ(strips(96), 32);
  EXPECT_EQ(strips(720), 16);
  EXPECT_EQ(strips(176), 16);
  EXPECT_EQ(strips(64), 32);  // at least two strips
  EXPECT_EQ(strips(16), 0);
  EXPECT_EQ(strips(100), 0);
  const auto narrow = [](int width) { return Volume::strip_width_for(width, VoxelOrder::NarrowStrips); };
  EXPECT_EQ(narrow(1280), 16);
  EXPECT_EQ(narrow(720), 16);
  EXPECT_EQ(narrow(100), 0);
  EXPECT_EQ(Volume::strip_width_for(1280, VoxelOrder::Rows), 0);
}

TEST(VoxelOrder, WidthsNoStripDividesKeepRows) {
  const Volume volume = noise_volume(100, 8, 2, 3, VoxelOrder::Strips);
  EXPECT_EQ(volume.order(), VoxelOrder::Rows);
  EXPECT_EQ(noise_volume(100, 8, 2, 3, VoxelOrder::NarrowStrips).order(), VoxelOrder::Rows);
  EXPECT_TRUE(volume.view().rows());
}

TEST(VoxelOrder, StripsHoldTheSameVoxelsAndGiveRowsBack) {
  for (const int channels : {1, 3, 4}) {
    const Volume strips = noise_volume(96, 13, 5, channels, VoxelOrder::Strips);
    ASSERT_EQ(strips.order(), VoxelOrder::Strips);
    const VolumeView v = strips.view();
    EXPECT_EQ(v.strip_width, 32);
    EXPECT_EQ(v.row_bytes, static_cast<std::size_t>(32 * channels));
    EXPECT_EQ(v.strip_bytes, static_cast<std::size_t>(32 * channels * 13));
    std::vector<std::uint8_t> rows(strips.layout().bytes());
    for (int t = 0; t < 5; ++t) {
      ASSERT_TRUE(strips.copy_rows_at(static_cast<std::size_t>(t), rows.data()));
      for (int y = 0; y < 13; ++y) {
        for (int x = 0; x < 96; ++x) {
          for (int c = 0; c < channels; ++c) {
            const std::uint8_t expected = test::noise(x, y, t, c);
            ASSERT_EQ(rows[(static_cast<std::size_t>(y) * 96 + static_cast<std::size_t>(x)) * channels + c], expected);
            ASSERT_EQ(v.frames[t][v.voxel_offset(x, y) + static_cast<std::size_t>(c)], expected) << x << "," << y;
          }
        }
      }
    }
    EXPECT_FALSE(strips.copy_rows_at(5, rows.data()));
  }
}

TEST(VoxelOrder, RollingStripsKeepTimeOrder) {
  MemoryBudget budget(std::uint64_t{1} << 20);
  Volume ring = std::move(Volume::create({32, 2, 1}, 3, budget, "ring", VoxelOrder::Strips).value());
  std::vector<std::uint8_t> frame(64);
  for (int k = 0; k < 5; ++k) {
    for (std::size_t i = 0; i < frame.size(); ++i)
      frame[i] = static_cast<std::uint8_t>(static_cast<std::size_t>(10 * k) + i % 7);
    ring.push(frame.data());
  }
  std::vector<std::uint8_t> rows(64);
  for (std::size_t t = 0; t < 3; ++t) {
    ASSERT_TRUE(ring.copy_rows_at(t, rows.data()));
    for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i], 10 * (t + 2) + i % 7);
  }
}

// Oblique planes whose rows cross many strip boundaries, forwards and
// backwards in x, partly outside the volume, with steps above and below one
// voxel so that every column position inside a strip is a footprint's first.
const Plane kPlanes[] = {
    plane_from_axes({-3.2, 1.1, 2.0}, {0.93, 0.11, 0.17}, {-0.05, 0.61, 0.12}),
    plane_from_axes({130.3, -2.4, 18.7}, {-0.71, 0.05, -0.09}, {0.03, 0.47, 0.05}),
    plane_from_axes({0.37, 0.21, 0.4}, {0.257, 0.013, 0.031}, {0.011, 0.29, 0.07}),
    plane_from_axes({-0.5, -0.5, 3.5}, {1, 0, 0}, {0, 1, 0}),
    plane_from_axes({10.6, -0.5, -0.5}, {0, 0, 0.2}, {0, 1, 0}),  // a y-t cross-section at x = 10.6
};

TEST(VoxelOrder, ResamplingStripsEqualsRowsByteForByte) {
  for (const int width : {128, 96, 48}) {
    for (const int channels : {1, 2, 3, 4}) {
      const Volume rows = noise_volume(width, 37, 23, channels, VoxelOrder::Rows);
      const Volume strips = noise_volume(width, 37, 23, channels, VoxelOrder::Strips);
      const Volume narrow = noise_volume(width, 37, 23, channels, VoxelOrder::NarrowStrips);
      ASSERT_EQ(strips.order(), VoxelOrder::Strips);
      ASSERT_EQ(narrow.order(), VoxelOrder::NarrowStrips);
      for (const Plane& plane : kPlanes) {
        for (auto interp : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
          const Image expected = sample(rows, plane, 157, 61, interp, 1);
          for (const int threads : {1, 2}) {
            ASSERT_EQ(sample(narrow, plane, 157, 61, interp, threads).pixels, expected.pixels)
                << "narrow strips, width " << width << ", " << channels << " channels, interp "
                << static_cast<int>(interp) << ", plane origin " << plane.origin.x;
            const Image got = sample(strips, plane, 157, 61, interp, threads);
            ASSERT_EQ(got.pixels, expected.pixels)
                << "width " << width << ", " << channels << " channels, interp " << static_cast<int>(interp)
                << ", plane origin " << plane.origin.x << ", threads " << threads;
          }
        }
      }
    }
  }
}

// The AVX-512 linear kernel is the AVX2 one four pixels at a time: same bytes.
TEST(Kernels, Avx512LinearGivesTheAvx2Bytes) {
  if (!avx512_kernels_run()) GTEST_SKIP() << "this CPU has no AVX-512 (F, BW, VL): the kernel is not used here";
  for (const VoxelOrder order : {VoxelOrder::Rows, VoxelOrder::Strips, VoxelOrder::NarrowStrips}) {
    for (const int channels : {3, 4}) {
      for (const int extra : {0, 9}) {  // evenly spaced frames, and a wrapped ring
        const Volume volume = noise_volume(128, 37, 23, channels, order, extra);
        for (const Plane& plane : kPlanes) {
          for (const int width : {157, 8, 13}) {  // runs of whole blocks, of one, and a block and a tail
            limit_kernels(KernelLimit::Avx2);
            const Image avx2 = sample(volume, plane, width, 61, Interpolation::Linear, 1);
            limit_kernels(KernelLimit::Best);
            const Image best = sample(volume, plane, width, 61, Interpolation::Linear, 2);
            ASSERT_EQ(best.pixels, avx2.pixels) << channels << " channels, width " << width << ", plane origin "
                                                << plane.origin.x << ", extra " << extra;
          }
        }
      }
    }
  }
}

// Rows long enough that the AVX-512 kernel puts its straddling pixels right
// in the middle of a run (it keeps up to 128 at a time): x steps of 0.047
// voxel stay ~21 pixels on each strip's last column, so a 2600-pixel row has
// ~150 straddling pixels in narrow strips. Rows, narrow strips, the AVX2
// kernel and the best one must give the same bytes.
TEST(Kernels, LongRunsOfStraddlingPixelsGiveTheRowOrderBytes) {
  const Plane plane = plane_from_axes({0.3, 0.4, 0.6}, {0.047, 0.0009, 0.0083}, {0.013, 0.31, 0.05});
  for (const int channels : {3, 4}) {
    const Volume rows = noise_volume(128, 37, 23, channels, VoxelOrder::Rows);
    const Volume narrow = noise_volume(128, 37, 23, channels, VoxelOrder::NarrowStrips);
    ASSERT_EQ(narrow.order(), VoxelOrder::NarrowStrips);
    limit_kernels(KernelLimit::Avx2);
    const Image expected = sample(rows, plane, 2600, 61, Interpolation::Linear, 1);
    const Image avx2 = sample(narrow, plane, 2600, 61, Interpolation::Linear, 1);
    limit_kernels(KernelLimit::Best);
    const Image best = sample(narrow, plane, 2600, 61, Interpolation::Linear, 2);
    ASSERT_EQ(avx2.pixels, expected.pixels) << channels << " channels";
    ASSERT_EQ(best.pixels, expected.pixels) << channels << " channels";
  }
}

TEST(VoxelOrder, TheRayCasterRefusesStrips) {
  const Volume strips = noise_volume(96, 13, 5, 3, VoxelOrder::Strips);
  Image out;
  const auto rendered = render_view(strips.view(), ViewSettings{}, out);
  ASSERT_FALSE(rendered);
  EXPECT_NE(rendered.error().message.find("row order"), std::string::npos) << rendered.error().message;
}

TEST(VoxelOrder, TheRenderOrderIsStripsWhereTheKernelsWalkThem) {
#if defined(__x86_64__)
  const bool avx2 = __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("fma") != 0;
  // The hand-written kernels where they run, else the portable ones (narrow strips).
  EXPECT_EQ(fastest_voxel_order(Interpolation::Linear), VoxelOrder::NarrowStrips);
  EXPECT_EQ(fastest_voxel_order(Interpolation::Nearest), VoxelOrder::NarrowStrips);
  EXPECT_EQ(fastest_voxel_order(Interpolation::Cubic), avx2 ? VoxelOrder::Strips : VoxelOrder::NarrowStrips);
#else
  EXPECT_EQ(fastest_voxel_order(Interpolation::Linear), VoxelOrder::NarrowStrips);
  EXPECT_EQ(fastest_voxel_order(Interpolation::Cubic), VoxelOrder::NarrowStrips);
#endif
  // Grey volumes take the portable kernels, which read wide strips fastest, on every CPU.
  EXPECT_EQ(fastest_voxel_order(Interpolation::Linear, 1), VoxelOrder::Strips);
  EXPECT_EQ(fastest_voxel_order(Interpolation::Cubic, 1), VoxelOrder::Strips);
  EXPECT_EQ(fastest_voxel_order(Interpolation::Nearest, 1), fastest_voxel_order(Interpolation::Nearest));
}

// Planes whose pixel rows step one voxel along x (x-t cross-sections,
// frames, planes tilted in y-t only) read whole rows: the volume is loaded
// in rows for them, and in the kernels' strips as soon as one plane is not.
TEST(VoxelOrder, PlanesAlongXAreLoadedInRows) {
  const std::vector<Plane> along_x = {plane_from_axes({-0.5, 359.5, -0.5}, {1, 0, 0}, {0, 0, 0.36}),
                                      plane_from_axes({-0.5, -0.5, 10}, {1, 0, 0}, {0, 1, 0}),
                                      plane_from_axes({-0.5, -0.5, 10}, {1, 0, 0}, {0, 1, 0.2})};
  std::vector<Plane> mixed = along_x;
  mixed.push_back(plane_from_axes({-0.5, -0.5, 10}, {1, 0, 0.1}, {0, 1, 0}));
  const SoftwareRenderer software;
  for (const Interpolation interpolation : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
    for (const int channels : {1, 3, 4}) {
      EXPECT_EQ(fastest_voxel_order(interpolation, channels, along_x), VoxelOrder::Rows);
      EXPECT_EQ(software.preferred_order(interpolation, channels, along_x), VoxelOrder::Rows);
      EXPECT_EQ(fastest_voxel_order(interpolation, channels, mixed), fastest_voxel_order(interpolation, channels));
      EXPECT_EQ(fastest_voxel_order(interpolation, channels, {}), fastest_voxel_order(interpolation, channels));
      EXPECT_EQ(software.preferred_order(interpolation, channels, mixed), fastest_voxel_order(interpolation, channels));
    }
  }
}

// Planes nearly perpendicular to t (slow motion: a row stays in one frame
// for a few hundred pixels) read contiguous rows faster where the kernel
// interpolates grey (bench BM_OrderByTimeStep); steeper planes, nearest and
// the portable RGB kernels keep their strips.
TEST(VoxelOrder, PlanesNearlyPerpendicularToTAreLoadedInRowsWhereThatReadsFaster) {
  const std::vector<Plane> slow = {plane_from_axes({-20.5, -10.5, 100}, {0.97, 0.02, 0.005}, {-0.02, 0.99, 0.004}),
                                   plane_from_axes({-20.5, -10.5, 120}, {0.97, 0.02, -0.004}, {-0.02, 0.99, 0.0})};
  const std::vector<Plane> steep = {plane_from_axes({-100.5, -50.5, 20}, {0.95, 0.05, 0.15}, {-0.04, 0.98, 0.1})};
  std::vector<Plane> mixed = slow;
  mixed.push_back(steep[0]);
  EXPECT_EQ(fastest_voxel_order(Interpolation::Linear, 1, slow), VoxelOrder::Rows);
  EXPECT_EQ(fastest_voxel_order(Interpolation::Cubic, 1, slow), VoxelOrder::Rows);
  EXPECT_EQ(fastest_voxel_order(Interpolation::Nearest, 1, slow), fastest_voxel_order(Interpolation::Nearest, 1));
  EXPECT_EQ(fastest_voxel_order(Interpolation::Linear, 3, slow), fastest_voxel_order(Interpolation::Linear, 3));
  for (const Interpolation interpolation : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
    for (const int channels : {1, 3}) {
      EXPECT_EQ(fastest_voxel_order(interpolation, channels, steep), fastest_voxel_order(interpolation, channels));
      EXPECT_EQ(fastest_voxel_order(interpolation, channels, mixed), fastest_voxel_order(interpolation, channels));
    }
  }
#if defined(__x86_64__)
  const bool avx2 = __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("fma") != 0;
  // The hand-written RGB cubic reads rows faster; the portable one strips.
  EXPECT_EQ(fastest_voxel_order(Interpolation::Cubic, 3, slow),
            avx2 ? VoxelOrder::Rows : fastest_voxel_order(Interpolation::Cubic, 3));
  limit_kernels(KernelLimit::Portable);
  EXPECT_EQ(fastest_voxel_order(Interpolation::Cubic, 3, slow), fastest_voxel_order(Interpolation::Cubic, 3));
  limit_kernels(KernelLimit::Best);
#else
  EXPECT_EQ(fastest_voxel_order(Interpolation::Cubic, 3, slow), VoxelOrder::NarrowStrips);
#endif
}

}  // namespace
}  // namespace stfx
