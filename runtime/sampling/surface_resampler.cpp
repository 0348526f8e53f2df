#include "sampling/surface_resampler.h"

#include <cmath>
#include <cstring>
#include <utility>

#include "sampling/generic_samples.h"
#include "sampling/kernels_avx2.h"
#include "sampling/kernels_avx512.h"
#include "sampling/kernels_fixed.h"
#include "sampling/kernels_hwy.h"

namespace stfx {

namespace {

using generic::Geometry;

// The widest grid (the output sizes CLI sizes allow: 32768).
constexpr int kMaxGridWidth = 32768;

// The interior of the fixed-point kernels along one axis of `size` voxels:
// the limits resampler.cpp's plan_row() clips plane rows to.
struct Interior {
  double lo;
  double hi;
};

Interior interior(Interpolation interpolation, int size) {
  const double m = kernels::kFixedMargin;
  switch (interpolation) {
    case Interpolation::Nearest:
      return {-0.5 + m, size - 0.5 - m};
    case Interpolation::Linear:
      return {m, size - 1 - m};
    case Interpolation::Cubic:
      return {1 + m, size - 2 - m};
  }
  return {0, -1};
}

// The hand-written AVX-512 linear kernel for 3 and 4 channels where it runs
// (as for planes: resampler.cpp's run_x86_kernel), fed points instead of a
// walk; false: the portable kernel.
template <int C>
bool run_x86_points(const kernels::RowGeometry& rg, const kernels::PointRun& run, std::uint8_t* out) {
#if defined(STFX_HAVE_X86_KERNELS)
  if constexpr (C >= 3) {
    if (kernel_limit_now() == KernelLimit::Best && kernels::cpu_has_avx512() && kernels::fits_block_offsets(rg)) {
      kernels::linear_points_avx512<C>(rg, run.x, run.y, run.t, run.n, out);
      return true;
    }
  }
#endif
  (void)rg, (void)run, (void)out;
  return false;
}

// generic::inside()'s bounds in grid units: a grid number n is the voxel
// coordinate n / 65536 exactly, so n / 65536 >= lo exactly when n >=
// ceil(lo 65536) (lo 65536 is exact: a power of two), and alike above.
// kNoPoint is below every bound.
PointInterior volume_bounds(const Geometry& g) {
  const int sizes[3] = {g.w, g.h, g.d};
  PointInterior bounds;
  for (int a = 0; a < 3; ++a) {
    bounds.lo[a] = static_cast<std::int32_t>(std::ceil((-0.5 - generic::kTolerance) * kGridOne));
    bounds.hi[a] = static_cast<std::int32_t>(std::floor((sizes[a] - 0.5 + generic::kTolerance) * kGridOne));
  }
  return bounds;
}

// Where the run of bytes equal to kind[from] that starts at `from` ends:
// eight bytes at a time while they all match, then one by one.
inline int run_end(const std::uint8_t* kind, int from, int width) {
  const std::uint8_t value = kind[from];
  const std::uint64_t all = 0x0101010101010101ULL * value;
  int end = from + 1;
  for (; end + 8 <= width; end += 8) {
    std::uint64_t word = 0;
    std::memcpy(&word, kind + end, sizeof word);
    if (word != all) break;
  }
  while (end < width && kind[end] == value) ++end;
  return end;
}

// `count` pixels of the background.
template <int C>
inline void fill_pixels(std::uint8_t* out, int count, const std::uint8_t* background) {
  for (int k = 0; k < count; ++k) {
    for (int c = 0; c < C; ++c) out[static_cast<std::size_t>(k) * C + c] = background[c];
  }
}

// One pixel that is not a kernel point: background, or the generic path.
template <int C, Interpolation I>
inline void sample_generic(const Geometry& g, const SurfaceGrid& grid, std::size_t at, const SampleSettings& settings,
                           std::uint8_t* px) {
  const std::int32_t gx = grid.x[at];
  const double x = gx / kGridOne;
  const double y = grid.y[at] / kGridOne;
  const double t = grid.t[at] / kGridOne;
  if (gx == kNoPoint || !generic::inside(g, x, y, t)) {
    std::memcpy(px, settings.background.data(), C);
  } else if constexpr (I == Interpolation::Nearest) {
    generic::sample_nearest<C>(g, x, y, t, px);
  } else if constexpr (I == Interpolation::Linear) {
    generic::sample_linear<C>(g, x, y, t, px);
  } else {
    generic::sample_cubic<C>(g, x, y, t, px);
  }
}

// Each row in runs: consecutive points inside the kernels' interior go to
// the vector kernels (cubic: the scalar twin point by point), the others
// one by one to the generic path.
template <int C, Interpolation I>
void sample_rows(const Geometry& g, const SurfaceGrid& grid, Image& out, const SampleSettings& settings) {
  const kernels::RowGeometry rg{g.w, g.h, g.d, g.row_bytes, g.frames, g.shift, g.mask, g.strip_bytes, g.frame_pitch};
  // The interior in grid units: x == kNoPoint (INT32_MIN) is never inside.
  const PointInterior in = kernel_interior(I, g.w, g.h, g.d);
  const PointInterior bounds = volume_bounds(g);
  kernels::PointBoxes boxes{};
  for (int a = 0; a < 3; ++a) {
    boxes.kernel_lo[a] = in.lo[a], boxes.kernel_hi[a] = in.hi[a];
    boxes.volume_lo[a] = bounds.lo[a], boxes.volume_hi[a] = bounds.hi[a];
  }
  const int width = grid.width;
#pragma omp parallel for schedule(static) num_threads(settings.threads) if (settings.threads > 1)
  for (int j = 0; j < grid.height; ++j) {
    std::uint8_t* row = out.row(j);
    const std::size_t base = grid.index(0, j);
    const std::int32_t* xs = &grid.x[base];
    const std::int32_t* ys = &grid.y[base];
    const std::int32_t* ts = &grid.t[base];
    // What each point takes, all at once (portable SIMD): the kernels (2),
    // the generic path (1, a point on the volume's border) or the background
    // (0: no point, or outside the volume). Then the runs of each.
    std::uint8_t kernel_point[kMaxGridWidth];
    kernels::classify_points({xs, ys, ts, width}, boxes, kernel_point);
    for (int i = 0; i < width;) {
      if (kernel_point[i] == 0) {
        const int end = run_end(kernel_point, i, width);
        fill_pixels<C>(row + static_cast<std::size_t>(i) * C, end - i, settings.background.data());
        i = end;
        continue;
      }
      if (kernel_point[i] == 1) {
        sample_generic<C, I>(g, grid, base + i, settings, row + static_cast<std::size_t>(i) * C);
        ++i;
        continue;
      }
      const int end = run_end(kernel_point, i, width);
      const kernels::PointRun run{xs + i, ys + i, ts + i, end - i};
      std::uint8_t* to = row + static_cast<std::size_t>(i) * C;
      if constexpr (I == Interpolation::Nearest) {
        kernels::nearest_points_simd(C, rg, run, to);
      } else if constexpr (I == Interpolation::Linear) {
        if (!run_x86_points<C>(rg, run, to)) kernels::linear_points_simd(C, rg, run, to);
      } else {
        for (int k = 0; k < run.n; ++k) {
          const kernels::FixedWalk walk{
              std::int64_t{run.x[k]} << 16, std::int64_t{run.y[k]} << 16, std::int64_t{run.t[k]} << 16, 0, 0, 0};
          kernels::cubic_run_fixed<C>(rg, walk, k, k, to);
        }
      }
      i = end;
    }
  }
}

template <int C>
void sample_channels(const Geometry& g, const SurfaceGrid& grid, Image& out, const SampleSettings& settings) {
  switch (settings.interpolation) {
    case Interpolation::Nearest:
      sample_rows<C, Interpolation::Nearest>(g, grid, out, settings);
      break;
    case Interpolation::Linear:
      sample_rows<C, Interpolation::Linear>(g, grid, out, settings);
      break;
    case Interpolation::Cubic:
      sample_rows<C, Interpolation::Cubic>(g, grid, out, settings);
      break;
  }
}

}  // namespace

PointInterior kernel_interior(Interpolation interpolation, int w, int h, int d) {
  PointInterior out{};
  const int sizes[3] = {w, h, d};
  for (int a = 0; a < 3; ++a) {
    const Interior in = interior(interpolation, sizes[a]);
    out.lo[a] = static_cast<std::int32_t>(std::ceil(in.lo * kGridOne));
    out.hi[a] = static_cast<std::int32_t>(std::floor(in.hi * kGridOne));
  }
  return out;
}

Result<void> resample_points(const VolumeView& volume, const SurfaceGrid& grid, Image& out,
                             const SampleSettings& settings) {
  if (out.layout.width != grid.width || out.layout.height != grid.height || out.layout.channels != volume.channels) {
    return internal_error("resample_points: the output is not the grid's size or the volume's channels");
  }
  if (grid.width > kMaxGridWidth) return bad_input("surfaces sample outputs at most 32768 pixels wide");
  if (volume.width > kGridLimit || volume.height > kGridLimit || volume.depth > kGridLimit) {
    return bad_input("surfaces sample volumes of at most 32767 voxels along each axis; this one is " +
                     std::to_string(volume.width) + " x " + std::to_string(volume.height) + " x " +
                     std::to_string(volume.depth));
  }
  const Geometry g = generic::geometry_of(volume);
  if (g.d == 0 || g.w == 0 || g.h == 0) {
    generic::fill_background(out, settings);
    return {};
  }
  generic::for_channels(volume.channels, [&]<int C>() { sample_channels<C>(g, grid, out, settings); });
  return {};
}

}  // namespace stfx
