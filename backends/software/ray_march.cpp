// The software ray caster's march, compiled once per Highway target (x86:
// SSSE3, SSE4, AVX2, AVX-512; arm: NEON, SVE; EMU128 elsewhere) and chosen at
// run time (cast_tile): ray_caster.cpp builds a render's CastState and
// spreads its tiles over threads; this file casts each tile. The whole march
// is inlined into each target's render_tile, so its four-sample kernels
// (ray_four-inl.h) and its 4-lane bookkeeping run with that target's
// instructions. Built with -ffp-contract=off: every target gives the same
// bytes (tests/view_test.cpp pins each one).
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <type_traits>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "software/ray_march.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
// foreach_target.h re-includes this file once per target, before highway.h.
#include <hwy/highway.h>

#include <glm/geometric.hpp>

#include "software/ray_bricks.h"
#include "software/ray_four-inl.h"
#include "software/ray_march.h"
#include "software/ray_sampling.h"
#include "software/ray_tables.h"

HWY_BEFORE_NAMESPACE();
namespace stfx::ray::HWY_NAMESPACE {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kClear = 1 - 0.99f;  // composite stops once it lets through no more light than this

std::uint8_t to_byte(double value) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
}

struct Ray {
  glm::dvec3 o{0};
  glm::dvec3 d{0};
  double anchor = 0;  // parameter of the plane through voxel (0, 0, 0): samples at anchor + k * step
  int k0 = 0;         // first and last sample to visit (inside the box, and the content's depth range)
  int k1 = -1;
  int box_k0 = 0;  // first and last sample inside the box
  int box_k1 = -1;
  [[nodiscard]] double param(int k, double step) const { return anchor + k * step; }
};

class Caster {
 public:
  explicit Caster(const CastState& state)
      : s_(state.settings),
        bricks_(state.bricks),
        geometry_(state.geometry),
        t_(state.tables),
        grid_(state.grid),
        lo_(state.lo),
        hi_(state.hi),
        four_ok_(state.four_ok) {}

  // Pixels [i0, i1) x [j0, j1) of `out`. The march is inlined here, so
  // all of it runs with this target's instructions (the same values: no FMA,
  // the file is built with -ffp-contract=off).
  template <bool kRgb>
  void render_tile(int i0, int i1, int j0, int j1, Image& out) const {
    for (int j = j0; j < j1; ++j) render_span<kRgb>(j, i0, i1, out.row(j));
  }

 private:
  template <bool kRgb>
  [[gnu::always_inline]] void render_span(int j, int i0, int i1, std::uint8_t* row) const {
    for (int i = i0; i < i1; ++i) {
      std::uint8_t* px = row + 3 * static_cast<std::size_t>(i);
      px[0] = s_.background[0];
      px[1] = s_.background[1];
      px[2] = s_.background[2];
      Ray ray;
      if (!make_ray(i, j, ray)) continue;
      if (t_.clip_to_content && !clip_to_content(i, j, ray)) continue;
      switch (s_.mode) {
        case ViewMode::Composite:
          composite<kRgb>(ray, px);
          break;
        case ViewMode::Mip:
          extremum<kRgb, true>(ray, px);
          break;
        case ViewMode::MinIp:
          extremum<kRgb, false>(ray, px);
          break;
        case ViewMode::Iso:
          iso<kRgb>(ray, px);
          break;
      }
    }
  }

  bool make_ray(int i, int j, Ray& ray) const {
    geometry_.ray(i + 0.5, j + 0.5, ray.o, ray.d);
    double s_in = -kInf;
    double s_out = kInf;
    for (int a = 0; a < 3; ++a) {
      if (ray.d[a] == 0) {
        if (ray.o[a] < lo_[a] || ray.o[a] > hi_[a]) return false;
        continue;
      }
      const double t1 = (lo_[a] - ray.o[a]) / ray.d[a];
      const double t2 = (hi_[a] - ray.o[a]) / ray.d[a];
      s_in = std::max(s_in, std::min(t1, t2));
      s_out = std::min(s_out, std::max(t1, t2));
    }
    if (!(s_in <= s_out)) return false;
    ray.anchor = glm::dot(-ray.o, ray.d);
    ray.k0 = static_cast<int>(std::ceil((s_in - ray.anchor) / s_.step));
    ray.k1 = static_cast<int>(std::floor((s_out - ray.anchor) / s_.step));
    ray.box_k0 = ray.k0;
    ray.box_k1 = ray.k1;
    return ray.k0 <= ray.k1;
  }

  // Narrows an orthographic ray to the depth range of the bricks that
  // matter and may cover its pixel (build_content_depth); false when none
  // is left and there is nothing to seed.
  bool clip_to_content(int i, int j, Ray& ray) const {
    double lo = 0, hi = 0;
    t_.content.range(i, j, lo, hi);
    if (!(lo <= hi)) {
      ray.k0 = ray.k1 + 1;
      return t_.seeds;
    }
    // Sample k lies at depth origin + anchor + k * step (ray.d is the view's forward).
    const double origin = glm::dot(ray.o - geometry_.centre, ray.d);
    const double first = std::floor((lo - origin - ray.anchor) / s_.step);
    const double last = std::ceil((hi - origin - ray.anchor) / s_.step);
    if (first > ray.k0) ray.k0 = static_cast<int>(std::min(first, static_cast<double>(ray.k1) + 1));
    if (last < ray.k1) ray.k1 = static_cast<int>(std::max(last, static_cast<double>(ray.k0) - 1));
    return t_.seeds || ray.k0 <= ray.k1;
  }

  [[nodiscard]] glm::dvec3 point(const Ray& ray, int k) const { return ray.o + ray.param(k, s_.step) * ray.d; }

  [[nodiscard]] Track track(const Ray& ray) const {
    const glm::dvec3 base = ray.o + ray.anchor * ray.d;
    const glm::dvec3 delta = s_.step * ray.d;
    Track tr;
    for (int a = 0; a < 3; ++a) {
      tr.base[static_cast<std::size_t>(a)] = static_cast<float>(base[a]);
      tr.delta[static_cast<std::size_t>(a)] = static_cast<float>(delta[a]);
    }
    return tr;
  }

  // A sample at or after k that is still in k's brick, as far along as an
  // estimate can safely go: on each axis the last sample before the brick's
  // face minus a margin far above float's error (positions are monotonic in
  // k). The march steps on from there one sample at a time.
  [[nodiscard]] int brick_jump(const Ray& ray, const Track& tr, int k) const {
    const int sizes[3] = {grid_.w, grid_.h, grid_.d};
    const int counts[3] = {bricks_->count_x(), bricks_->count_y(), bricks_->count_t()};
    double jump = ray.k1 + 1;
    for (int a = 0; a < 3; ++a) {
      const double d = tr.delta[static_cast<std::size_t>(a)];
      int i0 = 0, i1 = 0;  // the cell locate() picks for sample k; its brick column
      float f = 0;
      axis_cell(tr.at(a, k), sizes[a], i0, i1, f);
      const int column = i0 >> BrickMap::kShift;
      double face = 0;
      if (d > 0 && column + 1 < counts[a]) {
        face = (column + 1) * BrickMap::kSize - kMargin;
      } else if (d < 0 && column > 0) {
        face = column * BrickMap::kSize + kMargin;
      } else {
        continue;
      }
      const double estimate = (face - tr.base[static_cast<std::size_t>(a)]) / d;
      auto whole = static_cast<double>(static_cast<std::int64_t>(estimate));  // floor, without a libm call
      if (whole > estimate) whole -= 1;
      jump = std::min(jump, whole);
    }
    return jump <= k ? k : static_cast<int>(jump);
  }

  // Whether sample k lies in [0, size - 1) on every axis: there locate()
  // clamps nothing and a cell's far corner is the next voxel.
  [[nodiscard]] bool interior(const Track& tr, int k) const {
    const float x = tr.at(0, k), y = tr.at(1, k), t = tr.at(2, k);
    return x >= 0.0f && y >= 0.0f && t >= 0.0f && x < static_cast<float>(grid_.w - 1) &&
           y < static_cast<float>(grid_.h - 1) && t < static_cast<float>(grid_.d - 1);
  }

  // Walks the samples of `ray`: skip(lo, hi) says a brick (or cube of
  // bricks) whose samples lie in [lo, hi] may be jumped over (asked when the
  // ray enters it; kDynamicSkip: its answer depends on the ray so far),
  // visit(k, sample) returns false to stop; visit_four(k, lums) visits grey
  // samples k .. k + 3 (lanes of lums) at once, in their order, as visit()
  // would (a mode may vectorise it); reject(pairs) says the four samples of
  // those voxels cannot change the pixel (they are then not blended).
  // Positions are monotonic in k on each axis, so the interior samples are
  // one run [first, last]: it takes the unclamped paths (the same values, bit
  // for bit; grey volumes four samples at a time), the ends near the box's
  // faces the clamped one.
  template <bool kRgb, bool kDynamicSkip, class Skip, class Visit, class VisitFour, class Reject>
  [[gnu::always_inline]] void march(const Ray& ray, Skip&& skip, Visit&& visit, VisitFour&& visit_four,
                                    Reject&& reject) const {
    const Track tr = track(ray);
    int first = ray.k0;
    while (first <= ray.k1 && !interior(tr, first)) ++first;
    int last = ray.k1;
    while (last >= first && !interior(tr, last)) --last;
    int current = -1;       // the brick of the previous sample
    bool skipping = false;  // whether its samples are jumped over
    // Whether sample k (in brick b) is visited; moves k past the samples of
    // a brick that is jumped over.
    const auto enter = [&](int b, int& k) __attribute__((always_inline)) {
      if (b != current) {
        current = b;
        skipping = t_.static_skip[static_cast<std::size_t>(b)] != 0 || skip(bricks_->min(b), bricks_->max(b));
        if (skipping) k = brick_jump(ray, tr, k);
      }
      if (skipping) ++k;
      return !skipping;
    };
    // Interior samples k .. k + 3 of a grey volume; returns false when
    // visit_four() stopped the ray. Fours whose voxels reject() are not
    // blended: a mode rejects only samples that cannot change the pixel.
    const auto four = [&](int k) __attribute__((always_inline)) {
      const FourCells cells = four_cells(tr, k);
      const FourPairs pairs = load_four(grid_, cells);
      return reject(pairs) || visit_four(k, blend_four(pairs, cells));
    };
    // The interior run's fours [k, end) of a grey volume with bricks, in
    // jumps and runs; returns false when visit_four() stopped the ray, else
    // leaves k where fewer than four interior samples are left.
    // A jump is exact: it leaves a cube of bricks around k's brick that are
    // all skipped (the brick alone, or the widest cube whose range the mode
    // skips) at its first sample outside, solved against the samples' own
    // positions, so no sample of a walked brick is ever jumped over.
    // A run needs no exactness: visiting samples that could have been
    // skipped changes nothing (a mode skips only samples that cannot change
    // the pixel). It visits whole fours with no test up to about where the
    // ray leaves the cube around k's brick that holds no brick worth a jump
    // (ViewTables::run_radius).
    const CubeWalk cubes(tr);
    const auto walk_bricks = [&](int& k, int end) __attribute__((always_inline)) {
      while (k + 4 <= end) {
        int column[3];
        for (int a = 0; a < 3; ++a) column[a] = static_cast<int>(tr.at(a, k)) >> BrickMap::kShift;
        const int b = bricks_->index(column);
        const auto brick = static_cast<std::size_t>(b);
        if (t_.static_skip[brick] != 0 || skip(bricks_->min(b), bricks_->max(b))) {
          int r = t_.static_skip[brick] != 0 ? t_.cube_radius[brick] : 0;
          if constexpr (kDynamicSkip) {
            while (r < BrickMap::kCubeRadii && skip(bricks_->cube_min(r + 1, b), bricks_->cube_max(r + 1, b))) ++r;
          }
          k = cubes.exact_exit(k, end, column, r);
          continue;
        }
        const int run_end = cubes.rough_exit(k, end, column, t_.run_radius[brick]);
        do {
          if (!four(k)) return false;
          k += 4;
        } while (k < run_end && k + 4 <= end);
      }
      return true;
    };
    // Samples [k, end) on one path; returns false when visit() stopped the ray.
    const auto run = [&]<bool kInterior>(int& k, int end) __attribute__((always_inline)) {
      if constexpr (kInterior && !kRgb) {
        if (four_ok_ && bricks_ != nullptr) {
          if (!walk_bricks(k, end)) return false;
          current = -1;  // the rest, sample by sample, asks again
        } else if (four_ok_) {
          for (; k + 4 <= end; k += 4) {
            if (!four(k)) return false;
          }
        }
      }
      while (k < end) {
        Cell cell{};
        const float x = tr.at(0, k), y = tr.at(1, k), t = tr.at(2, k);
        if constexpr (kInterior) {
          cell.x0 = static_cast<int>(x);
          cell.y0 = static_cast<int>(y);
          cell.t0 = static_cast<int>(t);
          cell.x1 = cell.x0 + 1;
          cell.y1 = cell.y0 + 1;
          cell.t1 = cell.t0 + 1;
          cell.fx = x - static_cast<float>(cell.x0);
          cell.fy = y - static_cast<float>(cell.y0);
          cell.ft = t - static_cast<float>(cell.t0);
        } else {
          cell = locate(grid_, x, y, t);
        }
        if (bricks_ != nullptr && !enter(bricks_->index(cell.x0, cell.y0, cell.t0), k)) continue;
        if (!visit(k, sample_at<kRgb, kInterior>(grid_, cell))) return false;
        ++k;
      }
      return true;
    };
    int k = ray.k0;
    if (!run.template operator()<false>(k, std::min(first, ray.k1 + 1))) return;
    if (!run.template operator()<true>(k, last + 1)) return;
    run.template operator()<false>(k, ray.k1 + 1);
  }

  // visit_four for a visit with no vector form: the four one by one.
  template <class Visit>
  static auto one_by_one(Visit& visit) {
    return [&visit](int k, Floats4 lums) __attribute__((always_inline)) {
      for (int i = 0; i < 4; ++i) {
        Sample v;
        v.lum = lums[i];
        v.rgb = {v.lum, v.lum, v.lum};
        if (!visit(k + i, v)) return false;
      }
      return true;
    };
  }

  // Front to back: a sample of opacity a and colour c adds clear * (a c) to
  // the colour and leaves clear * (1 - a) of the light (clear: what the
  // samples so far let through); the ray stops once clear <= 1 - 0.99.
  template <bool kRgb>
  [[gnu::always_inline]] void composite(const Ray& ray, std::uint8_t* px) const {
    Floats4 colour{0, 0, 0, 0};
    float clear = 1;
    const bool own_colour = kRgb && s_.color;
    const auto visit = [&](int, const Sample& v) __attribute__((always_inline)) {
      if (!t_.passes(v.lum)) return true;
      const std::size_t idx = static_cast<std::size_t>(lut_index(v.lum));
      const float a = t_.alpha[idx];
      if (a <= 0) return true;
      colour += clear * (own_colour ? a * Floats4{v.rgb[0], v.rgb[1], v.rgb[2], 1} : t_.weighted[idx]);
      clear *= t_.keep[idx];
      return clear > kClear;
    };
    // The same for grey samples, with no branch: a sample outside the window
    // or of no opacity takes table entry kNothing (adds 0, keeps all the
    // light), which leaves colour and clear as they were, bit for bit.
    const auto visit_four = [&](int, Floats4 lums) __attribute__((always_inline)) {
      Ints4 idx = lut_indices(lums);
      if (!t_.window_all) idx = (lums >= t_.low) & (lums <= t_.high) ? idx : Ints4{} + ViewTables::kNothing;
      const auto at = [&](int lane) { return static_cast<std::size_t>(idx[lane]); };
      const float c1 = clear * t_.keep[at(0)];
      const float c2 = c1 * t_.keep[at(1)];
      const float c3 = c2 * t_.keep[at(2)];
      const float c4 = c3 * t_.keep[at(3)];
      if (__builtin_expect(c4 > kClear, 1)) {
        colour += clear * t_.weighted[at(0)];
        colour += c1 * t_.weighted[at(1)];
        colour += c2 * t_.weighted[at(2)];
        colour += c3 * t_.weighted[at(3)];
        clear = c4;
        return true;
      }
      for (int lane = 0; lane < 4; ++lane) {  // the ray stops in this four
        colour += clear * t_.weighted[at(lane)];
        clear *= t_.keep[at(lane)];
        if (!(clear > kClear)) return false;
      }
      return true;
    };
    // A four whose voxels all have no opacity adds nothing (a sample lies
    // between its voxels, and so does its table index).
    march<kRgb, false>(
        ray, [](float, float) { return false; }, visit, visit_four,
        [&](const FourPairs& pairs)
            __attribute__((always_inline)) { return all_within<true>(pairs, t_.transparent_up_to); });
    for (std::size_t c = 0; c < 3; ++c) px[c] = to_byte(colour[c] + clear * s_.background[c]);
  }

  template <bool kRgb, bool kMax>
  [[gnu::always_inline]] void extremum(const Ray& ray, std::uint8_t* px) const {
    const bool per_channel = kRgb && s_.color;
    // Beyond every luminance: a lane still at `start` has seen no sample.
    const float start = kMax ? -1.0f : 256.0f;
    std::array<float, 3> best{start, start, start};
    bool found = false;  // per channel
    // The extremum of the luminances seen, per lane (the scalar path uses
    // lane 0): max / min do not depend on the order, so this is the scalar one.
    Floats4 best_lum = Floats4{} + start;
    // Fours whose every voxel is at most (MinIP: at least) `limit`, which
    // never passes the extremum so far, cannot change it (all_within).
    int limit = kMax ? -1 : 256;
    if (t_.seeds && (ray.k0 > ray.box_k0 || ray.k1 < ray.box_k1) && t_.passes(t_.seed)) {
      best_lum[0] = t_.seed;  // the samples clipped off (build_content_depth)
      limit = static_cast<int>(t_.seed);
    }
    const auto extreme = [](Floats4 a, Floats4 b) { return kMax ? (a < b ? b : a) : (b < a ? b : a); };
    const auto overall = [&] {
      const Floats4 halves = extreme(best_lum, __builtin_shufflevector(best_lum, best_lum, 2, 3, 0, 1));
      return extreme(halves, __builtin_shufflevector(halves, halves, 1, 0, 3, 2))[0];
    };
    march<kRgb, true>(
        ray,
        [&](float lo, float hi) __attribute__((always_inline)) {
          if (per_channel) return false;
          const float so_far = overall();
          if (so_far == start) return false;
          // The pixel is lround(best): a brick whose samples cannot pass the
          // rounding boundary beyond the current byte cannot change it.
          // best >= 0 here, so the truncation rounds half up as to_byte's lround does.
          const double shown =
              static_cast<int>(static_cast<double>(so_far) + 0.5);  // NOLINT(bugprone-incorrect-roundings)
          return kMax ? hi + kMargin < shown + 0.5 : lo - kMargin >= shown - 0.5;
        },
        [&](int, const Sample& v) __attribute__((always_inline)) {
          if (!t_.passes(v.lum)) return true;
          if (per_channel) {
            found = true;
            for (std::size_t c = 0; c < 3; ++c)
              best[c] = kMax ? std::max(best[c], v.rgb[c]) : std::min(best[c], v.rgb[c]);
          } else {
            best_lum[0] = kMax ? std::max(best_lum[0], v.lum) : std::min(best_lum[0], v.lum);
          }
          return true;
        },
        [&](int, Floats4 lums) __attribute__((always_inline)) {
          const Ints4 pass = (lums >= t_.low) & (lums <= t_.high);
          best_lum = extreme(best_lum, pass ? lums : Floats4{} + start);
          const float so_far = overall();
          // The voxel bound of reject(): floor / ceiling of the extremum so
          // far (which is >= 0 and <= 256 once a sample passed).
          const int whole = static_cast<int>(so_far);
          limit = kMax || static_cast<float>(whole) == so_far ? whole : whole + 1;
          return true;
        },
        [&](const FourPairs& pairs) __attribute__((always_inline)) { return all_within<kMax>(pairs, limit); });
    const float lum = overall();
    if (per_channel ? !found : lum == start) return;
    for (std::size_t c = 0; c < 3; ++c) px[c] = to_byte(per_channel ? best[c] : lum);
  }

  template <bool kRgb>
  void iso(const Ray& ray, std::uint8_t* px) const {
    int hit = ray.k1 + 1;
    const auto visit = [&](int k, const Sample& v) __attribute__((always_inline)) {
      if (v.lum < s_.iso || !t_.passes(v.lum)) return true;
      hit = k;
      return false;
    };
    march<kRgb, false>(
        ray, [](float, float) { return false; }, visit, one_by_one(visit), [](const FourPairs&) { return false; });
    if (hit > ray.k1) return;
    // Refine between the previous sample (recomputed: skipping must not matter) and the hit.
    double s = ray.param(hit, s_.step);
    const float now = sample<kRgb>(grid_, locate(grid_, point(ray, hit))).lum;
    if (hit > ray.box_k0) {
      const float before = sample<kRgb>(grid_, locate(grid_, point(ray, hit - 1))).lum;
      if (before < s_.iso && now > before) s -= s_.step * (1.0 - (s_.iso - before) / (now - before));
    }
    const glm::dvec3 p = ray.o + s * ray.d;
    const auto lum_at = [&](double dx, double dy, double dt) {
      return static_cast<double>(sample<kRgb>(grid_, locate(grid_, p + glm::dvec3(dx, dy, dt))).lum);
    };
    const glm::dvec3 gradient{lum_at(1, 0, 0) - lum_at(-1, 0, 0), lum_at(0, 1, 0) - lum_at(0, -1, 0),
                              lum_at(0, 0, 1) - lum_at(0, 0, -1)};
    const double length = glm::length(gradient);
    const glm::dvec3 normal = length > 0 ? -gradient / length : -ray.d;
    const double ndl = std::abs(glm::dot(normal, -ray.d));  // headlight: light and half vector along the view
    const double shade = 0.12 + 0.68 * ndl + 0.2 * std::pow(ndl, 32.0);
    const Sample base = sample<kRgb>(grid_, locate(grid_, p));
    for (std::size_t c = 0; c < 3; ++c) {
      const double colour = kRgb && s_.color ? static_cast<double>(base.rgb[c]) : 255.0;
      px[c] = to_byte(std::min(255.0, colour * shade));
    }
  }

  // Borrowed from the render's CastState (it outlives every tile); the grid
  // and the box are copied (read in the hot loops).
  const ViewSettings& s_;
  const BrickMap* bricks_;
  const ViewGeometry& geometry_;
  const ViewTables& t_;
  Grid grid_;
  glm::dvec3 lo_;
  glm::dvec3 hi_;
  bool four_ok_;
};

}  // namespace

void CastTile(const CastState& state, bool rgb, int i0, int i1, int j0, int j1, Image& out) {
  const Caster caster(state);
  if (rgb) {
    caster.render_tile<true>(i0, i1, j0, j1, out);
  } else {
    caster.render_tile<false>(i0, i1, j0, j1, out);
  }
}

}  // namespace stfx::ray::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace stfx::ray {

HWY_EXPORT(CastTile);

void cast_tile(const CastState& state, bool rgb, int i0, int i1, int j0, int j1, Image& out) {
  HWY_DYNAMIC_DISPATCH(CastTile)(state, rgb, i0, i1, j0, j1, out);
}

}  // namespace stfx::ray
#endif  // HWY_ONCE
