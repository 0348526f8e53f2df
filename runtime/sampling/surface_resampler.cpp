#include "sampling/surface_resampler.h"

#include <bit>
#include <cstring>

#include "sampling/generic_samples.h"
#include "sampling/kernels_fixed.h"
#include "sampling/kernels_hwy.h"

namespace stfx {

namespace {

using generic::Geometry;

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

template <int C, Interpolation I>
void sample_rows(const Geometry& g, const SurfaceGrid& grid, Image& out, const SampleSettings& settings) {
  const kernels::RowGeometry rg{g.w, g.h, g.d, g.row_bytes, g.frames, g.shift, g.mask, g.strip_bytes, g.frame_pitch};
  const Interior ix = interior(I, g.w);
  const Interior iy = interior(I, g.h);
  const Interior it = interior(I, g.d);
  const int width = grid.width;
#pragma omp parallel for schedule(static) num_threads(settings.threads) if (settings.threads > 1)
  for (int j = 0; j < grid.height; ++j) {
    std::uint8_t* row = out.row(j);
    const std::size_t base = grid.index(0, j);
    for (int i = 0; i < width; ++i) {
      std::uint8_t* px = row + static_cast<std::size_t>(i) * C;
      const std::int32_t gx = grid.x[base + i];
      const double x = gx / kGridOne;
      const double y = grid.y[base + i] / kGridOne;
      const double t = grid.t[base + i] / kGridOne;
      if (gx == kNoPoint || !generic::inside(g, x, y, t)) {
        std::memcpy(px, settings.background.data(), C);
        continue;
      }
      if (x >= ix.lo && x <= ix.hi && y >= iy.lo && y <= iy.hi && t >= it.lo && t <= it.hi) {
        const kernels::FixedWalk walk{std::int64_t{gx} << 16,
                                      std::int64_t{grid.y[base + i]} << 16,
                                      std::int64_t{grid.t[base + i]} << 16,
                                      0,
                                      0,
                                      0};
        if constexpr (I == Interpolation::Nearest) {
          kernels::nearest_run_fixed<C>(rg, walk, i, i, row);
        } else if constexpr (I == Interpolation::Linear) {
          kernels::linear_run_fixed<C>(rg, walk, i, i, row);
        } else {
          kernels::cubic_run_fixed<C>(rg, walk, i, i, row);
        }
        continue;
      }
      if constexpr (I == Interpolation::Nearest) {
        generic::sample_nearest<C>(g, x, y, t, px);
      } else if constexpr (I == Interpolation::Linear) {
        generic::sample_linear<C>(g, x, y, t, px);
      } else {
        generic::sample_cubic<C>(g, x, y, t, px);
      }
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

Result<void> resample_points(const VolumeView& volume, const SurfaceGrid& grid, Image& out,
                             const SampleSettings& settings) {
  if (out.layout.width != grid.width || out.layout.height != grid.height || out.layout.channels != volume.channels) {
    return internal_error("resample_points: the output is not the grid's size or the volume's channels");
  }
  if (volume.width > kGridLimit || volume.height > kGridLimit || volume.depth > kGridLimit) {
    return bad_input("surfaces sample volumes of at most 32767 voxels along each axis; this one is " +
                     std::to_string(volume.width) + " x " + std::to_string(volume.height) + " x " +
                     std::to_string(volume.depth));
  }
  Geometry g{volume.width, volume.height, volume.depth, volume.row_bytes, volume.frames};
  if (!volume.rows()) {
    g.shift = std::countr_zero(static_cast<unsigned>(volume.strip_width));
    g.mask = volume.strip_width - 1;
    g.strip_bytes = volume.strip_bytes;
  }
  g.frame_pitch = even_frame_pitch(volume.frames, volume.depth);
  if (g.d == 0 || g.w == 0 || g.h == 0) {
    for (int j = 0; j < out.layout.height; ++j) {
      for (int i = 0; i < out.layout.width; ++i) {
        std::memcpy(out.row(j) + static_cast<std::size_t>(i) * out.layout.channels, settings.background.data(),
                    static_cast<std::size_t>(out.layout.channels));
      }
    }
    return {};
  }
  switch (volume.channels) {
    case 1:
      sample_channels<1>(g, grid, out, settings);
      break;
    case 2:
      sample_channels<2>(g, grid, out, settings);
      break;
    case 3:
      sample_channels<3>(g, grid, out, settings);
      break;
    default:
      sample_channels<4>(g, grid, out, settings);
      break;
  }
  return {};
}

}  // namespace stfx
