// Hot loop of every render. Per output row, the range of pixels whose sample
// lies inside the volume is solved analytically (then checked exactly at its
// ends), so the inner loop has no bounds tests; neighbourhood indices are
// clamped for the half-voxel border. Channels are processed together as one
// 4-lane float vector (the volume keeps channels interleaved and 64 bytes of
// tail padding, so a 4-byte load at the last voxel is safe).
#include "sampling/resampler.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

#include "sampling/cubic_weights.h"
#include "sampling/generic_samples.h"
#include "sampling/kernels_avx2.h"
#include "sampling/kernels_avx512.h"
#include "sampling/kernels_fixed.h"
#include "sampling/kernels_hwy.h"
#include "sampling/kernels_x86.h"

namespace stfx {

Result<Interpolation> parse_interpolation(const std::string& name) {
  if (auto value = enum_from<Interpolation>(kInterpolations, name)) return *value;
  return bad_input("--interp: '" + name + "' is not one of nearest, linear, cubic");
}

namespace {

std::atomic<KernelLimit> kernel_limit{KernelLimit::Best};

using namespace generic;  // NOLINT(google-build-using-namespace): the generic samplers are this file's own, moved out
                          // to be shared

// The range [first, last] of i for which start + i * step lies inside, or first > last.
void inside_range(const Geometry& g, const glm::dvec3& start, const glm::dvec3& step, int width, int& first,
                  int& last) {
  double lo = 0.0;
  double hi = width - 1.0;
  const double lower[3] = {-0.5 - kTolerance, -0.5 - kTolerance, -0.5 - kTolerance};
  const double upper[3] = {g.w - 0.5 + kTolerance, g.h - 0.5 + kTolerance, g.d - 0.5 + kTolerance};
  for (int a = 0; a < 3; ++a) {
    if (step[a] == 0.0) {
      if (start[a] < lower[a] || start[a] > upper[a]) {
        first = 1;
        last = 0;
        return;
      }
      continue;
    }
    double i0 = (lower[a] - start[a]) / step[a];
    double i1 = (upper[a] - start[a]) / step[a];
    if (i0 > i1) std::swap(i0, i1);
    lo = std::max(lo, i0);
    hi = std::min(hi, i1);
  }
  if (lo > hi) {
    first = 1;
    last = 0;
    return;
  }
  first = static_cast<int>(std::ceil(lo));
  last = static_cast<int>(std::floor(hi));
  // The division can be off by one ulp: settle the ends with the exact test.
  const auto in = [&](int i) {
    const glm::dvec3 p = start + static_cast<double>(i) * step;
    return inside(g, p.x, p.y, p.z);
  };
  while (first > 0 && in(first - 1)) --first;
  while (first <= last && !in(first)) ++first;
  while (last < width - 1 && in(last + 1)) ++last;
  while (last >= first && !in(last)) --last;
}

// Narrows [first, last] to the pixels whose coordinate sx + i * ux lies in [lo, hi]
// (the same expression the kernels evaluate, so the ends agree exactly).
void clip_axis(double sx, double ux, double lo, double hi, int& first, int& last) {
  const auto ok = [&](int i) {
    const double x = sx + i * ux;
    return x >= lo && x <= hi;
  };
  if (first > last) return;
  if (ux == 0.0) {
    if (!ok(first)) last = first - 1;
    return;
  }
  double i0 = (lo - sx) / ux;
  double i1 = (hi - sx) / ux;
  if (i0 > i1) std::swap(i0, i1);
  const double a = std::max(static_cast<double>(first), std::ceil(i0));
  const double b = std::min(static_cast<double>(last), std::floor(i1));
  if (a > b) {
    last = first - 1;
    return;
  }
  int new_first = static_cast<int>(a);
  int new_last = static_cast<int>(b);
  while (new_first > first && ok(new_first - 1)) --new_first;
  while (new_first <= new_last && !ok(new_first)) ++new_first;
  while (new_last < last && ok(new_last + 1)) ++new_last;
  while (new_last >= new_first && !ok(new_last)) --new_last;
  first = new_first;
  last = new_last;
}

template <int C, Interpolation I>
inline void sample_generic(const Geometry& g, const glm::dvec3& start, const glm::dvec3& u, int first, int last,
                           std::uint8_t* row) {
  for (int i = first; i <= last; ++i) {
    const double x = start.x + i * u.x;
    const double y = start.y + i * u.y;
    const double t = start.z + i * u.z;
    std::uint8_t* px = row + static_cast<std::size_t>(i) * C;
    if constexpr (I == Interpolation::Nearest) {
      sample_nearest<C>(g, x, y, t, px);
    } else if constexpr (I == Interpolation::Linear) {
      sample_linear<C>(g, x, y, t, px);
    } else {
      sample_cubic<C>(g, x, y, t, px);
    }
  }
}

// One output row: where it starts in the volume, which pixels are inside
// [first, last], and which of those the SIMD kernel may take [a, b].
struct RowPlan {
  glm::dvec3 start;
  int first = 0;
  int last = -1;
  int a = 0;
  int b = -1;
  std::uint8_t* row = nullptr;
};

template <int C, Interpolation I>
void plan_row(const Geometry& g, const glm::dvec3& start, const glm::dvec3& u, int width, RowPlan& plan) {
  plan.start = start;
  inside_range(g, start, u, width, plan.first, plan.last);
  plan.a = plan.first;
  plan.b = plan.last;
  const double m = kernels::kFixedMargin;
  if constexpr (I == Interpolation::Nearest) {
    // The nearest kernels clamp; only keep fixed-point drift off the span's ends.
    clip_axis(start.x, u.x, -0.5 + m, g.w - 0.5 - m, plan.a, plan.b);
    clip_axis(start.y, u.y, -0.5 + m, g.h - 0.5 - m, plan.a, plan.b);
    clip_axis(start.z, u.z, -0.5 + m, g.d - 0.5 - m, plan.a, plan.b);
  } else if constexpr (I == Interpolation::Linear) {
    // x neighbours adjacent (x < W-1); y and t may reach the last row/frame.
    clip_axis(start.x, u.x, m, g.w - 1 - m, plan.a, plan.b);
    clip_axis(start.y, u.y, m, g.h - 1 - m, plan.a, plan.b);
    clip_axis(start.z, u.z, m, g.d - 1 - m, plan.a, plan.b);
  } else {
    // Cubic: all 4x4x4 taps inside.
    clip_axis(start.x, u.x, 1 + m, g.w - 2 - m, plan.a, plan.b);
    clip_axis(start.y, u.y, 1 + m, g.h - 2 - m, plan.a, plan.b);
    clip_axis(start.z, u.z, 1 + m, g.d - 2 - m, plan.a, plan.b);
  }
}

// The hand-written x86 kernel for this run, if one runs here and measured
// faster than the portable one (bench/resample_bench: Portable against
// Best); false: the portable kernel.
template <int C, Interpolation I>
bool run_x86_kernel(const kernels::RowGeometry& rg, const kernels::FixedWalk& walk, int a, int b, std::uint8_t* row) {
#if defined(STFX_HAVE_X86_KERNELS)
  const KernelLimit limit = kernel_limit.load(std::memory_order_relaxed);
  if (limit == KernelLimit::Portable || !kernels::cpu_has_avx2_fma() || !kernels::fits_block_offsets(rg)) {
    return false;
  }
  const bool avx512 = limit == KernelLimit::Best && kernels::cpu_has_avx512();
  // Nearest: none (the portable kernel measured 22-35% faster on RGB).
  // Linear: the AVX-512 one only. Held to AVX2 the portable kernel, in
  // integers too, measured 1.2x faster than the hand-written AVX2 one (RGB,
  // narrow strips, interleaved runs: 5.26 against 6.43 ms oblique, 3.65
  // against 4.44 slow) and was removed.
  if constexpr (C >= 3 && I == Interpolation::Linear) {
    if (!avx512) return false;
    kernels::linear_run_avx512<C>(rg, walk, a, b, row);
    return true;
  } else if constexpr (C >= 3 && I == Interpolation::Cubic) {
    kernels::cubic_run_blocks<C>(rg, walk, a, b, row);
    return true;
  }
#endif
  (void)rg, (void)walk, (void)a, (void)b, (void)row;
  return false;
}

// Pixels [lo, hi] of a planned row (a sub-range of [first, last]).
template <int C, Interpolation I>
inline void sample_span(const Geometry& g, const glm::dvec3& u, const RowPlan& plan, int lo, int hi) {
  const glm::dvec3& start = plan.start;
  const int a = std::max(lo, plan.a);
  const int b = std::min(hi, plan.b);
  if (a > b) {
    sample_generic<C, I>(g, start, u, lo, hi, plan.row);
    return;
  }
  sample_generic<C, I>(g, start, u, lo, a - 1, plan.row);
  const kernels::RowGeometry rg{g.w, g.h, g.d, g.row_bytes, g.frames, g.shift, g.mask, g.strip_bytes, g.frame_pitch};
  const kernels::FixedWalk walk = kernels::fixed_walk(start.x, start.y, start.z, u.x, u.y, u.z, a);
  if (I != Interpolation::Nearest && kernels::walks_along_x(walk)) {
    // x-t cross-sections, frames: whole rows of bytes, no gathers.
    if constexpr (I == Interpolation::Linear) {
      kernels::linear_along_x_simd(C, rg, walk, a, b, plan.row);
    } else if constexpr (I == Interpolation::Cubic) {
      kernels::cubic_along_x_simd(C, rg, walk, a, b, plan.row);
    }
  } else if (!run_x86_kernel<C, I>(rg, walk, a, b, plan.row)) {
    if constexpr (I == Interpolation::Nearest) {
      kernels::nearest_run_simd(C, rg, walk, a, b, plan.row);
    } else if constexpr (I == Interpolation::Linear) {
      kernels::linear_run_simd(C, rg, walk, a, b, plan.row);
    } else {
      kernels::cubic_run_simd(C, rg, walk, a, b, plan.row);
    }
  }
  sample_generic<C, I>(g, start, u, b + 1, hi, plan.row);
}

// Nearest on a plane whose x step is exactly one voxel along x (x-t
// cross-sections, a frame itself): the row's pixels [first, last] are one run
// of consecutive voxels of one row of one frame, copied (per strip in strip
// order), the same bytes as sample_nearest() pixel by pixel. False (nothing
// written) where that cannot be proven cheaply: a run clamped at an edge, or
// x + 0.5 within 1e-9 of an integer without being one (where a double's
// rounding could move one index).
template <int C>
bool copy_voxel_run(const Geometry& g, const glm::dvec3& start, int first, int last, std::uint8_t* row) {
  const double x0 = (start.x + first) + 0.5;
  const double frac = x0 - std::floor(x0);
  if (!(frac == 0.0 || (frac > 1e-9 && frac < 1.0 - 1e-9)) || std::abs(x0) > 1e9) return false;
  const int ix_first = floor_pos(x0);
  const int ix_last = floor_pos((start.x + last) + 0.5);
  if (ix_first < 0 || ix_last > g.w - 1 || ix_last - ix_first != last - first) return false;
  const int iy = clampi(floor_pos(start.y + 0.5), g.h - 1);
  const int it = clampi(floor_pos(start.z + 0.5), g.d - 1);
  const std::uint8_t* from = g.frames[it] + static_cast<std::size_t>(iy) * g.row_bytes;
  std::uint8_t* to = row + static_cast<std::size_t>(first) * C;
  int x = ix_first;
  int left = last - first + 1;
  const int strip = g.mask + 1;
  while (left > 0) {
    const int run = g.strip_bytes == 0 ? left : std::min(left, strip - (x & g.mask));
    if (run == strip && strip * C == 16) {
      // A whole grey narrow strip (16 bytes): one move, not a memcpy call
      // (80 of them a 1280-pixel row; the call cost 2/3 of the row).
      std::memcpy(to, from + column<C>(g, x), 16);
    } else {
      std::memcpy(to, from + column<C>(g, x), static_cast<std::size_t>(run) * C);
    }
    to += static_cast<std::size_t>(run) * C;
    x += run;
    left -= run;
  }
  return true;
}

template <int C, Interpolation I>
void resample_rows(const Geometry& g, const Plane& plane, Image& out, const SampleSettings& settings) {
  const int width = out.layout.width;
  const int height = out.layout.height;
  std::uint8_t background[4];
  std::memcpy(background, settings.background.data(), 4);
  const bool voxel_runs = I == Interpolation::Nearest && plane.u == glm::dvec3(1.0, 0.0, 0.0);

#pragma omp parallel for schedule(static) num_threads(settings.threads) if (settings.threads > 1)
  for (int j = 0; j < height; ++j) {
    RowPlan plan;
    plan.row = out.row(j);
    plan_row<C, I>(g, plane.origin + 0.5 * plane.u + (j + 0.5) * plane.v, plane.u, width, plan);
    const bool empty = plan.first > plan.last;
    const int bg_first = empty ? width : plan.first;
    const int bg_last = empty ? width - 1 : plan.last;
    for (int i = 0; i < bg_first; ++i) std::memcpy(plan.row + static_cast<std::size_t>(i) * C, background, C);
    for (int i = bg_last + 1; i < width; ++i) std::memcpy(plan.row + static_cast<std::size_t>(i) * C, background, C);
    if (empty) continue;
    if (voxel_runs && copy_voxel_run<C>(g, plan.start, plan.first, plan.last, plan.row)) continue;
    sample_span<C, I>(g, plane.u, plan, plan.first, plan.last);
  }
}

template <int C>
void resample_channels(const Geometry& g, const Plane& plane, Image& out, const SampleSettings& settings) {
  switch (settings.interpolation) {
    case Interpolation::Nearest:
      resample_rows<C, Interpolation::Nearest>(g, plane, out, settings);
      break;
    case Interpolation::Linear:
      resample_rows<C, Interpolation::Linear>(g, plane, out, settings);
      break;
    case Interpolation::Cubic:
      resample_rows<C, Interpolation::Cubic>(g, plane, out, settings);
      break;
  }
}

template <int C>
RowSpan span_for(const Geometry& g, Interpolation interpolation, const glm::dvec3& start, const glm::dvec3& step,
                 int width) {
  RowPlan plan;
  switch (interpolation) {
    case Interpolation::Nearest:
      plan_row<C, Interpolation::Nearest>(g, start, step, width, plan);
      break;
    case Interpolation::Linear:
      plan_row<C, Interpolation::Linear>(g, start, step, width, plan);
      break;
    case Interpolation::Cubic:
      plan_row<C, Interpolation::Cubic>(g, start, step, width, plan);
      break;
  }
  return {plan.first, plan.last, plan.a, plan.b};
}

}  // namespace

RowSpan row_span(int w, int h, int d, int channels, Interpolation interpolation, const glm::dvec3& start,
                 const glm::dvec3& step, int width) {
  const Geometry g{w, h, d, 0, nullptr};
  switch (channels) {
    case 1:
      return span_for<1>(g, interpolation, start, step, width);
    case 2:
      return span_for<2>(g, interpolation, start, step, width);
    case 3:
      return span_for<3>(g, interpolation, start, step, width);
    default:
      return span_for<4>(g, interpolation, start, step, width);
  }
}

void limit_kernels(KernelLimit limit) {
  kernel_limit.store(limit, std::memory_order_relaxed);
}

KernelLimit kernel_limit_now() {
  return kernel_limit.load(std::memory_order_relaxed);
}

bool limit_kernels_by_name(std::string_view name) {
  if (name == "portable") {
    limit_kernels(KernelLimit::Portable);
  } else if (name == "avx2") {
    limit_kernels(KernelLimit::Avx2);
    use_portable_kernel_target("AVX2");
  } else if (!name.empty()) {
    return false;
  }
  return true;
}

bool avx512_kernels_run() {
#if defined(STFX_HAVE_X86_KERNELS)
  return kernels::cpu_has_avx512();
#else
  return false;
#endif
}

VoxelOrder fastest_voxel_order(Interpolation interpolation, int channels) {
  // Grey linear and cubic (the portable kernels): a grey NarrowStrips row is
  // only 16 bytes, so a linear pair straddles two strips once in 16 pixels
  // and a gather is redone; wide strips measured fastest (bench: 1.24 ms a
  // frame against 1.66 narrow and 4.54 in rows).
  if (channels == 1 && interpolation != Interpolation::Nearest) return VoxelOrder::Strips;
#if defined(STFX_HAVE_X86_KERNELS)
  // The hand-written AVX2 cubic (RGB, RGBA).
  if (kernels::cpu_has_avx2_fma() && channels >= 3 && interpolation == Interpolation::Cubic) return VoxelOrder::Strips;
#endif
  // The portable kernels otherwise (bench BM_ComparedPortable, RGB, oblique
  // plane, AVX2 target): narrow strips 0.91 ms nearest, 3.1 linear, 16.9
  // cubic, against 2.9, 11.0 and 32.7 in rows; the AVX-512 linear kernel
  // reads narrow strips fastest too.
  return VoxelOrder::NarrowStrips;
}

namespace {

// The most frames a pixel row may step per pixel for rows to be read faster
// than strips by the interpolating kernels, or 0 (strips always). A row that
// stays in a frame for long runs reads contiguous bytes in rows, with no
// strip boundary to cross; one that changes frames often gains from a
// strip's neighbouring rows sharing pages. Measured with
// BM_OrderByTimeStep (1280x720 from 1280x720x256, 2 threads, AVX-512 and
// held to AVX2): grey linear rows win up to 0.02 frames a pixel (1.07 ms
// against 1.39 in strips at 0.005) and lose from 0.04; grey cubic win at
// 0.005 (5.9 against 6.9) and tie at 0.01; the hand-written RGB cubic wins
// up to 0.08 (7.2 against 9.7 at 0.005, 8.6 against 10.6 at 0.04). RGB
// linear ties at every step and the portable RGB kernels read narrow strips
// fastest, so those keep their strips.
double rows_below_time_step(Interpolation interpolation, int channels) {
  if (channels == 1) {
    if (interpolation == Interpolation::Linear) return 0.025;
    if (interpolation == Interpolation::Cubic) return 0.008;
  }
#if defined(STFX_HAVE_X86_KERNELS)
  if (channels >= 3 && interpolation == Interpolation::Cubic && kernels::cpu_has_avx2_fma() &&
      kernel_limit.load(std::memory_order_relaxed) != KernelLimit::Portable) {
    return 0.05;
  }
#endif
  return 0.0;
}

}  // namespace

VoxelOrder fastest_voxel_order(Interpolation interpolation, int channels, std::span<const Plane> planes) {
  if (planes.empty()) return fastest_voxel_order(interpolation, channels);
  const auto along_x = [](const Plane& plane) { return plane.u == glm::dvec3(1, 0, 0); };
  if (std::all_of(planes.begin(), planes.end(), along_x)) return VoxelOrder::Rows;
  const double limit = rows_below_time_step(interpolation, channels);
  const auto slow = [limit](const Plane& plane) { return std::abs(plane.u.z) < limit; };
  if (std::all_of(planes.begin(), planes.end(), slow)) return VoxelOrder::Rows;
  return fastest_voxel_order(interpolation, channels);
}

void resample(const VolumeView& volume, const Plane& plane, Image& out, const SampleSettings& settings) {
  const Geometry g = geometry_of(volume);
  if (g.d == 0 || g.w == 0 || g.h == 0) {
    fill_background(out, settings);
    return;
  }
  for_channels(volume.channels, [&]<int C>() { resample_channels<C>(g, plane, out, settings); });
}

}  // namespace stfx
