// Maximum and minimum intensity projection on the shear-warp base plane:
// every slice's two voxel rows (dense 8-bit fields of the principal axis'
// layout), interpolated with the slice's constant weights (per pixel in
// perspective), kept when the sample's luminance passes the window. Without
// a shear the weights are 1 and 0, so an axis-aligned MIP is exactly the
// per-pixel maximum over the slices.
//
// Crop box and cut plane apply to the sample's position (a sample outside
// is no sample); at voxel positions that is the voxel's own position.
#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "volumepro/shear_warp.h"

namespace stfx::volumepro {

namespace {

template <bool kMax>
[[gnu::always_inline]] inline float better(float value, float best) {
  return kMax ? (value > best ? value : best) : (value < best ? value : best);
}

// The interior of a parallel row, luminance only: no clamping, no branches
// (vectorised; an AVX2 clone is picked at run time where the CPU has it).
template <bool kMax>
[[gnu::always_inline]] inline void extremum_span(const std::uint8_t* a0, const std::uint8_t* a1, float w00, float w01,
                                                 float w10, float w11, float low, float high, float* best, int count) {
  for (int i = 0; i < count; ++i) {
    const float v = w00 * static_cast<float>(a0[i]) + w01 * static_cast<float>(a0[i + 1]) +
                    w10 * static_cast<float>(a1[i]) + w11 * static_cast<float>(a1[i + 1]);
    const bool keep = v >= low && v <= high;
    best[i] = keep ? better<kMax>(v, best[i]) : best[i];
  }
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define STFX_VP_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define STFX_VP_CLONES
#endif

STFX_VP_CLONES void max_span(const std::uint8_t* a0, const std::uint8_t* a1, float w00, float w01, float w10, float w11,
                             float low, float high, float* best, int count) {
  extremum_span<true>(a0, a1, w00, w01, w10, w11, low, high, best, count);
}

STFX_VP_CLONES void min_span(const std::uint8_t* a0, const std::uint8_t* a1, float w00, float w01, float w10, float w11,
                             float low, float high, float* best, int count) {
  extremum_span<false>(a0, a1, w00, w01, w10, w11, low, high, best, count);
}

struct Rows {
  const std::uint8_t* r0[4] = {};
  const std::uint8_t* r1[4] = {};
};

template <bool kMax>
void extremum_row(const BoardMemory& m, const Factor& f, const RenderParams& p, int fields, int j, float* best) {
  const float low = static_cast<float>(std::max(p.window_low, -1e30));
  const float high = static_cast<float>(std::min(p.window_high, 1e30));
  const int axes[3] = {f.a, f.b, f.c};
  int crop_lo[3] = {0, 0, 0};
  int crop_hi[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    crop_lo[k] = p.crop.lo[static_cast<std::size_t>(axes[k])];
    crop_hi[k] = p.crop.hi[static_cast<std::size_t>(axes[k])];
  }
  const glm::dvec3 normal = p.cut.enabled ? glm::normalize(p.cut.normal) : glm::dvec3(0);
  const int channels = fields == 4 ? 3 : 1;
  for (int n = 0, k = f.k_first; n < f.nc; ++n, k += f.k_step) {
    int r0 = 0, r1 = 0;
    float fy = 0;
    if (!slice_rows(f, j, k, r0, r1, fy)) continue;
    const double b_position = f.perspective ? f.eb + (j + f.v0 - f.eb) * slice_scale(f, k) : j + f.v0 + k * f.sb;
    if (p.crop.enabled &&
        (k < crop_lo[2] || k > crop_hi[2] || b_position < crop_lo[1] - 0.5 || b_position > crop_hi[1] + 0.5)) {
      continue;
    }
    const Columns columns = slice_columns(f, k);
    int lo = 0, hi = 0;
    valid_pixels(f, columns, lo, hi);
    if (p.crop.enabled) {
      lo = std::max(lo, static_cast<int>(std::ceil((crop_lo[0] - 0.5 - columns.offset) / columns.slope)));
      hi = std::min(hi, static_cast<int>(std::floor((crop_hi[0] + 0.5 - columns.offset) / columns.slope)));
    }
    if (lo > hi) continue;
    Rows rows;
    const LineSlot l0 = line_slot(m, f, k, r0);
    const LineSlot l1 = line_slot(m, f, k, r1);
    for (int c = 0; c < fields; ++c) {
      rows.r0[c] =
          field_of(m, f.layout, c, l0.slot) + static_cast<std::size_t>(l0.line) * static_cast<std::size_t>(f.na);
      rows.r1[c] =
          field_of(m, f.layout, c, l1.slot) + static_cast<std::size_t>(l1.line) * static_cast<std::size_t>(f.na);
    }
    int shift = 0;
    float fx = 0;
    if (!f.perspective) split(columns.offset, shift, fx);
    const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
    // The interior of a parallel row, luminance only: no clamping, no branches.
    int inner_lo = hi + 1;
    int inner_hi = hi;
    if (!f.perspective && fields == 1 && !p.cut.enabled) {
      inner_lo = std::max(lo, -shift);
      inner_hi = std::min(hi, f.na - 2 - shift);
      if (inner_lo <= inner_hi) {
        const std::uint8_t* a0 = rows.r0[0] + shift + inner_lo;
        const std::uint8_t* a1 = rows.r1[0] + shift + inner_lo;
        (kMax ? max_span : min_span)(a0, a1, w00, w01, w10, w11, low, high, best + inner_lo, inner_hi - inner_lo + 1);
      }
    }
    for (int i = lo; i <= hi; ++i) {
      if (i == inner_lo && inner_lo <= inner_hi) {
        i = inner_hi;
        continue;
      }
      int index = i + shift;
      float gx = fx;
      if (f.perspective) split(columns.at(i), index, gx);
      const auto ia = static_cast<std::size_t>(std::clamp(index, 0, f.na - 1));
      const auto ib = static_cast<std::size_t>(std::clamp(index + 1, 0, f.na - 1));
      const float v00 = (1 - gx) * (1 - fy), v01 = gx * (1 - fy), v10 = (1 - gx) * fy, v11 = gx * fy;
      const auto sample = [&](int c) {
        return v00 * static_cast<float>(rows.r0[c][ia]) + v01 * static_cast<float>(rows.r0[c][ib]) +
               v10 * static_cast<float>(rows.r1[c][ia]) + v11 * static_cast<float>(rows.r1[c][ib]);
      };
      const float lum = sample(0);
      if (!(lum >= low && lum <= high)) continue;
      if (p.cut.enabled) {
        const glm::dvec3 point = board_point(f, columns.at(i), b_position, k);
        if (!(cut_weight(p.cut, glm::dot(normal, point)) > 0)) continue;
      }
      if (channels == 1) {
        best[i] = better<kMax>(lum, best[i]);
      } else {
        for (int c = 0; c < 3; ++c) {
          float& b = best[3 * static_cast<std::size_t>(i) + static_cast<std::size_t>(c)];
          b = better<kMax>(sample(c + 1), b);
        }
      }
    }
  }
}

}  // namespace

void extremum_base_plane(const BoardMemory& m, const Factor& f, const RenderParams& params, int threads,
                         BasePlane& base) {
  const int fields = base.channels == 3 ? 4 : 1;
  const bool mip = params.mode == RayMode::Mip;
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads)
  for (int j = 0; j < f.height; ++j) {
    float* row = base.pixels.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(f.width) *
                                          static_cast<std::size_t>(base.channels);
    if (mip) {
      extremum_row<true>(m, f, params, fields, j, row);
    } else {
      extremum_row<false>(m, f, params, fields, j, row);
    }
  }
}

}  // namespace stfx::volumepro
