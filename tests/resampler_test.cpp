// The resampler's contract: the thesis plane example reproduces frames
// exactly, outside samples get the background, the half-voxel border clamps,
// interpolation modes behave, and threads never change a byte.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "geometry/plane_file.h"
#include "sampling/resampler.h"
#include "synthetic.h"
#include "test_support.h"

namespace stfx {
namespace {

Image sample(const Volume& volume, const Plane& plane, int w, int h, Interpolation interp, int threads = 1,
             std::uint8_t background = 0) {
  Image out;
  out.allocate({w, h, volume.layout().channels});
  SampleSettings settings;
  settings.interpolation = interp;
  settings.threads = threads;
  settings.background.fill(background);
  resample(volume.view(), plane, out, settings);
  return out;
}

bool same_as_frame(const Image& image, const Volume& volume, std::size_t t) {
  return std::memcmp(image.pixels.data(), volume.frame_at(t), image.pixels.size()) == 0;
}

TEST(Resampler, ThesisExampleRendersFrames0_50_100Exactly) {
  const Volume volume = test::coordinate_volume(40, 30, 101, 3);
  auto planes = read_plane_file(test::source_path("config/effects/thesis-example.plane"));
  ASSERT_TRUE(planes) << planes.error().message;
  const std::size_t expected[] = {0, 50, 100};
  for (auto interp : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
    for (std::size_t k = 0; k < 3; ++k) {
      const Image out = sample(volume, (*planes)[k], 40, 30, interp);
      EXPECT_TRUE(same_as_frame(out, volume, expected[k])) << "plane " << k << " interp " << static_cast<int>(interp);
    }
  }
}

TEST(Resampler, OutsideTheVolumeIsBackground) {
  const Volume volume = test::coordinate_volume(8, 8, 4);
  // A plane beyond the last frame (t = 3.5 + a bit) is all background.
  const Plane late = plane_from_axes({-0.5, -0.5, 3.6}, {1, 0, 0}, {0, 1, 0});
  const Image out = sample(volume, late, 8, 8, Interpolation::Linear, 1, 77);
  for (auto v : out.pixels) ASSERT_EQ(v, 77);
  // Shifted half the frame to the right: the right half is background.
  const Plane shifted = plane_from_axes({3.5, -0.5, 1}, {1, 0, 0}, {0, 1, 0});
  const Image half = sample(volume, shifted, 8, 8, Interpolation::Nearest, 1, 77);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) {
      const std::uint8_t v = half.row(y)[x];
      if (x < 4) {
        EXPECT_EQ(v, volume.frame_at(1)[y * 8 + x + 4]) << x << "," << y;
      } else {
        EXPECT_EQ(v, 77) << x << "," << y;
      }
    }
  }
}

TEST(Resampler, HalfVoxelBorderClampsInsteadOfBackground) {
  const Volume volume = test::coordinate_volume(8, 8, 4);
  // Samples at x = -0.4 .. lie inside the span [-0.5, 7.5]: clamped to column 0.
  const Plane plane = plane_from_axes({-0.9, -0.5, 0}, {1, 0, 0}, {0, 1, 0});
  const Image out = sample(volume, plane, 8, 8, Interpolation::Linear, 1, 200);
  for (int y = 0; y < 8; ++y) EXPECT_EQ(out.row(y)[0], volume.frame_at(0)[y * 8 + 0]);
}

TEST(Resampler, LinearIsTheMeanHalfwayBetweenFrames) {
  const Volume volume = test::coordinate_volume(16, 16, 8);
  const Plane between = plane_from_axes({-0.5, -0.5, 2.5}, {1, 0, 0}, {0, 1, 0});
  const Image out = sample(volume, between, 16, 16, Interpolation::Linear);
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 16; ++x) {
      const int a = volume.frame_at(2)[y * 16 + x];
      const int b = volume.frame_at(3)[y * 16 + x];
      if (std::abs(a - b) > 10) continue;  // skip the mod-256 wrap
      EXPECT_EQ(out.row(y)[x], static_cast<int>(std::floor((a + b) / 2.0 + 0.5)));
    }
  }
}

TEST(Resampler, NearestPicksTheClosestFrame) {
  const Volume volume = test::coordinate_volume(16, 16, 8);
  const Plane near2 = plane_from_axes({-0.5, -0.5, 2.4}, {1, 0, 0}, {0, 1, 0});
  EXPECT_TRUE(same_as_frame(sample(volume, near2, 16, 16, Interpolation::Nearest), volume, 2));
  const Plane near3 = plane_from_axes({-0.5, -0.5, 2.6}, {1, 0, 0}, {0, 1, 0});
  EXPECT_TRUE(same_as_frame(sample(volume, near3, 16, 16, Interpolation::Nearest), volume, 3));
}

TEST(Resampler, CubicReproducesLinearRampsAndInterpolatesKnots) {
  // Catmull-Rom reproduces linear functions exactly away from the clamped edges.
  MemoryBudget budget(1 << 26);
  Volume ramp = std::move(Volume::create({32, 4, 1}, 8, budget, "ramp").value());
  std::vector<std::uint8_t> frame(32 * 4);
  for (int t = 0; t < 8; ++t) {
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 32; ++x)
        frame[static_cast<std::size_t>(y * 32 + x)] = static_cast<std::uint8_t>(4 * x + 10 * t);
    ramp.push(frame.data());
  }
  const Plane oblique = plane_from_axes({1.25, -0.5, 2.3}, {0.75, 0, 0.05}, {0, 1, 0});
  const Image out = sample(ramp, oblique, 30, 4, Interpolation::Cubic);
  for (int i = 0; i < 30; ++i) {
    const glm::dvec3 p = sample_point(oblique, i, 1);
    if (p.x < 2 || p.x > 29 || p.z < 1 || p.z > 6) continue;
    EXPECT_NEAR(out.row(1)[i], 4 * p.x + 10 * p.z, 0.5 + 1e-3) << i;
  }
}

TEST(Resampler, ThreadCountNeverChangesTheOutput) {
  const Volume volume = test::moving_square(97, 61, 40, 3.3, 1.7, 9, 20, 3);
  const Plane oblique = plane_from_axes({-3.2, 1.1, 4.0}, {0.93, 0.11, 0.31}, {-0.05, 1.02, 0.12});
  for (auto interp : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
    const Image one = sample(volume, oblique, 101, 67, interp, 1);
    const Image two = sample(volume, oblique, 101, 67, interp, 2);
    const Image five = sample(volume, oblique, 101, 67, interp, 5);
    EXPECT_EQ(one.pixels, two.pixels);
    EXPECT_EQ(one.pixels, five.pixels);
  }
}

// A grey volume (the thesis's .id volumes, every plane of a YUV input) takes
// its own linear and cubic kernels; it must give what the same pixels give as RGB: at
// most one level from channel 0 of the RGB volume (exactly it where the RGB
// volume also takes a fixed-point kernel, x86), in row order and in strips,
// on planes slow in t, steep in t and an x-t cross-section.
TEST(Resampler, GreyLinearIsChannelZeroOfTheSameVolumeInRgb) {
  const int w = 96, h = 61, n = 40;
  for (const VoxelOrder order : {VoxelOrder::Rows, VoxelOrder::NarrowStrips}) {
    MemoryBudget budget(std::uint64_t{1} << 30);
    auto grey = Volume::create({w, h, 1}, n, budget, "grey", order);
    auto rgb = Volume::create({w, h, 3}, n, budget, "rgb", order);
    ASSERT_TRUE(grey && rgb);
    std::vector<std::uint8_t> g(static_cast<std::size_t>(w) * h);
    std::vector<std::uint8_t> c(g.size() * 3);
    std::uint32_t state = 99;
    for (int t = 0; t < n; ++t) {
      for (std::size_t i = 0; i < g.size(); ++i) {
        state = state * 1664525u + 1013904223u;
        g[i] = static_cast<std::uint8_t>(state >> 24);
        c[3 * i] = c[3 * i + 1] = c[3 * i + 2] = g[i];
      }
      grey->push(g.data());
      rgb->push(c.data());
    }
    const Plane planes[] = {
        plane_from_axes({-3.2, 1.1, 4.0}, {0.93, 0.11, 0.05}, {-0.05, 1.02, 0.02}),   // slow in t
        plane_from_axes({-10.7, -2.3, 0.5}, {0.97, 0.03, 0.41}, {-0.04, 0.99, 0.1}),  // steep in t
        plane_from_axes({-0.5, 30.25, -0.5}, {1, 0, 0}, {0, 0, 1}),                   // x-t cross-section
    };
    for (const Plane& plane : planes) {
      // Cubic: within one (the RGB kernels fuse multiply-adds where the CPU has them).
      const Image one_cubic = sample(*grey, plane, 101, 67, Interpolation::Cubic);
      const Image three_cubic = sample(*rgb, plane, 101, 67, Interpolation::Cubic);
      for (std::size_t i = 0; i < one_cubic.pixels.size(); ++i) {
        ASSERT_LE(std::abs(int{one_cubic.pixels[i]} - int{three_cubic.pixels[3 * i]}), 1) << "cubic, pixel " << i;
      }
      const Image one = sample(*grey, plane, 101, 67, Interpolation::Linear);
      const Image three = sample(*rgb, plane, 101, 67, Interpolation::Linear);
      int max_diff = 0;
      std::size_t differing = 0;
      for (std::size_t i = 0; i < one.pixels.size(); ++i) {
        const int diff = std::abs(int{one.pixels[i]} - int{three.pixels[3 * i]});
        max_diff = std::max(max_diff, diff);
        differing += diff != 0 ? 1 : 0;
      }
      EXPECT_LE(max_diff, 1);
#if defined(__x86_64__)
      EXPECT_EQ(differing, 0u) << "of " << one.pixels.size() << " pixels";
#endif
      const Image two_threads = sample(*grey, plane, 101, 67, Interpolation::Linear, 2);
      EXPECT_EQ(one.pixels, two_threads.pixels);
    }
  }
}

// Nearest on planes stepping exactly one voxel along x (x-t cross-sections,
// frames) copies runs of voxels: byte for byte what the contract's per-pixel
// rule gives (index = floor(p + 0.5), clamped; outside: background), in every
// channel count and voxel order, at half-voxel offsets, across strip
// boundaries, with the run clamped at the volume's edges, and off by a hair
// from an index boundary (where the copy must step aside).
void push_noise(Volume& volume, int from, int to) {
  const PlaneLayout& layout = volume.layout();
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(layout.width) * layout.height * layout.channels);
  for (int t = from; t < to; ++t) {
    std::uint32_t state = 2654435761u * static_cast<std::uint32_t>(t + 1);
    for (auto& byte : frame) {
      state = state * 1664525u + 1013904223u;
      byte = static_cast<std::uint8_t>(state >> 24);
    }
    volume.push(frame.data());
  }
}

// Linear blends in integers (x with 14-bit weights, y and t with 15-bit
// ones, each step rounded to 1/128 of a level): the byte is the exact
// trilinear blend rounded, except where the blend lies within 0.05 of a half
// (the weights' and the steps' rounding together stay below 0.05), and never
// off by more than one. Coarser arithmetic (8-bit weights: up to 0.5 off)
// fails this on noise.
TEST(Resampler, LinearIsTheExactBlendRoundedExceptNearHalves) {
  const int w = 90, h = 50, n = 30;
  for (const int channels : {1, 3}) {
    MemoryBudget budget(std::uint64_t{1} << 30);
    auto volume = Volume::create({w, h, channels}, n, budget, "noise", VoxelOrder::Rows);
    ASSERT_TRUE(volume);
    push_noise(*volume, 0, n);
    const auto voxel = [&](int x, int y, int t, int c) {
      return static_cast<double>(
          volume->frame_at(static_cast<std::size_t>(t))[(static_cast<std::size_t>(y) * w + x) * channels + c]);
    };
    const Plane planes[] = {
        plane_from_axes({-3.2, 1.1, 4.0}, {0.93, 0.11, 0.05}, {-0.05, 0.82, 0.02}),   // slow in t
        plane_from_axes({-10.7, -2.3, 0.5}, {0.97, 0.03, 0.31}, {-0.04, 0.99, 0.1}),  // steep in t
        plane_from_axes({0.3, 20.37, 0.1}, {1, 0, 0}, {0, 0, 0.41}),                  // x-t, off the voxels
    };
    for (const Plane& plane : planes) {
      const Image out = sample(*volume, plane, 101, 67, Interpolation::Linear);
      int checked = 0, near_half = 0, max_diff = 0;
      for (int j = 0; j < 67; ++j) {
        for (int i = 0; i < 101; ++i) {
          const glm::dvec3 p = sample_point(plane, i, j);
          if (p.x < 1 || p.x > w - 3 || p.y < 1 || p.y > h - 3 || p.z < 1 || p.z > n - 3) continue;
          const int x = static_cast<int>(std::floor(p.x)), y = static_cast<int>(std::floor(p.y));
          const int t = static_cast<int>(std::floor(p.z));
          const double fx = p.x - x, fy = p.y - y, ft = p.z - t;
          for (int c = 0; c < channels; ++c) {
            const auto row = [&](int yy, int tt) {
              return voxel(x, yy, tt, c) * (1 - fx) + voxel(x + 1, yy, tt, c) * fx;
            };
            const auto frame_blend = [&](int tt) { return row(y, tt) * (1 - fy) + row(y + 1, tt) * fy; };
            const double exact = frame_blend(t) * (1 - ft) + frame_blend(t + 1) * ft;
            const int got = out.pixels[(static_cast<std::size_t>(j) * 101 + i) * channels + c];
            const int diff = std::abs(got - static_cast<int>(std::floor(exact + 0.5)));
            max_diff = std::max(max_diff, diff);
            if (std::abs(exact - std::floor(exact) - 0.5) < 0.05) {
              ++near_half;
            } else {
              ASSERT_EQ(diff, 0) << "pixel " << i << "," << j << " channel " << c << ": exact " << exact << ", got "
                                 << got;
            }
            ++checked;
          }
        }
      }
      EXPECT_LE(max_diff, 1);
      EXPECT_GT(checked, 1000) << "the planes must cross the volume's interior";
      EXPECT_LT(near_half, checked / 5);
    }
  }
}

TEST(Resampler, NearestAlongXCopiesRunsWithThePerPixelRule) {
  const int w = 70, h = 23, n = 9;
  const Plane planes[] = {
      plane_from_axes({-0.5, 10.0, -0.5}, {1, 0, 0}, {0, 0, 0.3}),       // x-t, rows between voxels
      plane_from_axes({-6.25, -2.0, 3.2}, {1, 0, 0}, {0.01, 1.1, 0.2}),  // starts outside, tilted v
      plane_from_axes({3.5 - 1e-12, 0.0, 0.0}, {1, 0, 0}, {0, 1, 0.4}),  // x + 0.5 a hair below an integer
      plane_from_axes({40.0, 0.0, 8.0}, {1, 0, 0}, {0, 1, 0}),           // runs off the right edge
  };
  for (const int channels : {1, 2, 3, 4}) {
    for (const VoxelOrder order : {VoxelOrder::Rows, VoxelOrder::Strips, VoxelOrder::NarrowStrips}) {
      MemoryBudget budget(std::uint64_t{1} << 28);
      auto volume = Volume::create({w, h, channels}, n, budget, "runs", order);
      ASSERT_TRUE(volume);
      std::vector<std::vector<std::uint8_t>> frames(
          n, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * channels));
      std::uint32_t state = 7;
      for (auto& frame : frames) {
        for (auto& byte : frame) {
          state = state * 1664525u + 1013904223u;
          byte = static_cast<std::uint8_t>(state >> 24);
        }
        volume->push(frame.data());
      }
      for (const Plane& plane : planes) {
        const int ow = 90;
        const int oh = 17;
        const Image got = sample(*volume, plane, ow, oh, Interpolation::Nearest, 1, 33);
        for (int j = 0; j < oh; ++j) {
          for (int i = 0; i < ow; ++i) {
            const glm::dvec3 p = sample_point(plane, i, j);
            const bool inside =
                p.x >= -0.5 && p.x <= w - 0.5 && p.y >= -0.5 && p.y <= h - 0.5 && p.z >= -0.5 && p.z <= n - 0.5;
            for (int c = 0; c < channels; ++c) {
              const std::uint8_t value = got.pixels[(static_cast<std::size_t>(j) * ow + i) * channels + c];
              if (!inside) {
                // Within VTK's tolerance of the border either may hold; only check clear outsiders.
                if (p.x < -0.51 || p.x > w - 0.49 || p.y < -0.51 || p.y > h - 0.49 || p.z < -0.51 || p.z > n - 0.49) {
                  ASSERT_EQ(value, 33) << "outside, pixel " << i << "," << j;
                }
                continue;
              }
              const int x = std::clamp(static_cast<int>(std::floor(p.x + 0.5)), 0, w - 1);
              const int y = std::clamp(static_cast<int>(std::floor(p.y + 0.5)), 0, h - 1);
              const int t = std::clamp(static_cast<int>(std::floor(p.z + 0.5)), 0, n - 1);
              const std::uint8_t want = frames[t][(static_cast<std::size_t>(y) * w + x) * channels + c];
              ASSERT_EQ(value, want) << channels << " channels, order " << static_cast<int>(order) << ", pixel " << i
                                     << "," << j;
            }
          }
        }
      }
    }
  }
}

// Frames `from` .. `to - 1` of a fixed sequence of noise frames (noise in
// every byte, so a channel mixed up, a strip crossed wrongly or a lane
// misplaced shows) pushed into `volume`.
// The portable kernels give the same bytes on every SIMD target this CPU
// runs (each pinned in turn), for 1 to 4 channels and every interpolation, in
// every voxel order, on an offline volume (evenly spaced frames: the gather
// path) and on a wrapped ring holding the same frames (the lane-by-lane
// path), across row ends that leave a partial vector, on planes stepping
// one voxel along x (read as rows of bytes, the SCALAR target per pixel);
// and the hand-written
// x86 kernels give the same bytes (cubic: within one, as they fuse
// multiply-adds).
TEST(Resampler, EveryPortableTargetGivesTheSameBytes) {
  const std::vector<std::string> targets = portable_kernel_targets();
  ASSERT_FALSE(targets.empty());
  std::cout << "portable kernel targets here:";
  for (const std::string& t : targets) std::cout << " " << t;
  std::cout << " (running: " << portable_kernel_target() << ")\n";
  EXPECT_EQ(portable_kernel_target(), targets.front()) << "the best target runs by default";
  const int w = 96, h = 61, n = 40;
  const Plane planes[] = {
      plane_from_axes({-3.2, 1.1, 4.0}, {0.93, 0.11, 0.31}, {-0.05, 1.02, 0.12}),  // steep in t
      plane_from_axes({-7.7, -1.6, 2.5}, {0.71, -0.02, 0.03}, {0.04, 0.64, 0.2}),  // slow in t, magnified
      // Nearly perpendicular to t, a voxel a pixel: 16 lanes span 15 columns
      // (grey windows: cubic's second window).
      plane_from_axes({-5.3, 3.2, 8.1}, {0.97, 0.004, 0.002}, {-0.01, 0.9, 0.05}),
      plane_from_axes({-0.2, 30.25, -0.5}, {1, 0, 0}, {0, 0, 0.55}),  // x-t, rows of bytes
      plane_from_axes({-3.5, -0.5, 7.25}, {1, 0, 0}, {0, 1, 0.1}),    // along x, voxel centres
      // x-t with taps of weight 0 skipped: x on voxel centres (between rows
      // 30 and 31, as the bench's), and x and t on voxel centres.
      plane_from_axes({-0.5, 30.5, -0.5}, {1, 0, 0}, {0, 0, 0.55}),
      plane_from_axes({-0.5, 12.25, 3.5}, {1, 0, 0}, {0, 0, 1}),
  };
  for (const int channels : {1, 2, 3, 4}) {
    for (const Interpolation interp : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
      for (const Plane& plane : planes) {
        std::vector<std::uint8_t> first;
        for (const VoxelOrder order : {VoxelOrder::Rows, VoxelOrder::Strips, VoxelOrder::NarrowStrips}) {
          MemoryBudget budget(std::uint64_t{1} << 30);
          auto offline = Volume::create({w, h, channels}, n, budget, "offline", order);
          auto ring = Volume::create({w, h, channels}, n, budget, "ring", order);
          ASSERT_TRUE(offline && ring);
          push_noise(*offline, 9, n + 9);
          push_noise(*ring, 0, n + 9);  // wraps: frames 9 .. 48 held
          const auto where = [&](const std::string& target, const Volume* volume) {
            return target + (volume == &*ring ? ", ring" : ", offline") + ", order " +
                   std::to_string(static_cast<int>(order)) + ", " + std::to_string(channels) + " channels, interp " +
                   std::to_string(static_cast<int>(interp));
          };
          limit_kernels(KernelLimit::Portable);
          for (const std::string& target : targets) {
            use_portable_kernel_target(target);
            ASSERT_EQ(portable_kernel_target(), target);
            for (const Volume* volume : {&*offline, &*ring}) {
              const Image out = sample(*volume, plane, 103, 67, interp);
              if (first.empty()) {
                first = out.pixels;
              } else {
                ASSERT_EQ(out.pixels, first) << where(target, volume);
              }
            }
          }
          use_portable_kernel_target("");
          // The hand-written kernels: the best (AVX-512 where it runs) and the AVX2 ones.
          for (const KernelLimit limit : {KernelLimit::Best, KernelLimit::Avx2}) {
            limit_kernels(limit);
            for (const Volume* volume : {&*offline, &*ring}) {
              const Image out = sample(*volume, plane, 103, 67, interp);
              ASSERT_EQ(out.pixels.size(), first.size());
              int most = 0;
              std::size_t at = 0;
              for (std::size_t i = 0; i < first.size(); ++i) {
                const int off = std::abs(out.pixels[i] - first[i]);
                if (off > most) most = off, at = i;
              }
              EXPECT_LE(most, interp == Interpolation::Cubic ? 1 : 0)
                  << where(limit == KernelLimit::Best ? "best kernels" : "AVX2 kernels", volume) << ", byte " << at;
            }
          }
          limit_kernels(KernelLimit::Best);
        }
      }
    }
  }
  EXPECT_EQ(portable_kernel_target(), targets.front());
}

TEST(Resampler, RollingVolumeSamplesInTimeOrder) {
  MemoryBudget budget(1 << 26);
  Volume ring = std::move(Volume::create({4, 4, 1}, 3, budget, "ring").value());
  std::vector<std::uint8_t> frame(16);
  for (int k = 0; k < 5; ++k) {  // pushes 0..4; holds 2, 3, 4
    std::fill(frame.begin(), frame.end(), static_cast<std::uint8_t>(10 * k));
    ring.push(frame.data());
  }
  ASSERT_EQ(ring.size(), 3u);
  EXPECT_EQ(ring.frame_by_age(0)[0], 40);
  EXPECT_EQ(ring.frame_by_age(2)[0], 20);
  EXPECT_EQ(ring.frame_by_index(3)[0], 30);
  EXPECT_EQ(ring.frame_by_index(1), nullptr);
  EXPECT_EQ(ring.frame_by_index(5), nullptr);
  const Plane t0 = plane_from_axes({-0.5, -0.5, 0}, {1, 0, 0}, {0, 1, 0});
  EXPECT_EQ(sample(ring, t0, 4, 4, Interpolation::Linear).pixels[0], 20);
  const Plane t15 = plane_from_axes({-0.5, -0.5, 1.5}, {1, 0, 0}, {0, 1, 0});
  EXPECT_EQ(sample(ring, t15, 4, 4, Interpolation::Linear).pixels[0], 35);
}

TEST(Volume, RefusesWhatExceedsTheBudgetBeforeAllocating) {
  MemoryBudget budget(1000);
  auto volume = Volume::create({100, 100, 3}, 10, budget, "clip.mp4");
  ASSERT_FALSE(volume);
  EXPECT_EQ(volume.error().kind, ErrorKind::BadInput);
  EXPECT_NE(volume.error().message.find("clip.mp4 needs"), std::string::npos) << volume.error().message;
  auto overflow = Volume::create({32768, 32768, 4}, std::size_t{1} << 40, budget, "huge");
  ASSERT_FALSE(overflow);
  EXPECT_NE(overflow.error().message.find("overflows"), std::string::npos);
}

TEST(Volume, OverheadIsUnderOnePercent) {
  const auto bytes = Volume::bytes_needed({176, 144, 1}, 300);
  ASSERT_TRUE(bytes);
  EXPECT_LT(static_cast<double>(*bytes), 176.0 * 144 * 300 * 1.01);
}

TEST(MemoryBudget, ParsesSizes) {
  EXPECT_EQ(MemoryBudget::parse("512M")->limit(), 512ull << 20);
  EXPECT_EQ(MemoryBudget::parse("2G")->limit(), 2ull << 30);
  EXPECT_EQ(MemoryBudget::parse("1000")->limit(), 1000u);
  EXPECT_FALSE(MemoryBudget::parse("lots"));
  EXPECT_FALSE(MemoryBudget::parse("-5G"));
  EXPECT_FALSE(MemoryBudget::parse("200%"));
}

}  // namespace
}  // namespace stfx
