#include "software/ray_caster.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace stfx {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMargin = 1e-3;  // brick tests are conservative by this much (float rounding)
constexpr float kOpaque = 0.99f;  // early ray termination

int thread_count(int requested) {
  return requested > 0 ? requested : std::max(1, omp_get_max_threads());
}

struct Grid {
  const std::uint8_t* const* frames = nullptr;
  std::size_t row = 0;
  int channels = 1;
  int w = 0;
  int h = 0;
  int d = 0;
};

// The trilinear cell of a point (clamped to the voxel centres' range).
struct Cell {
  int x0, y0, t0, x1, y1, t1;
  float fx, fy, ft;
};

[[gnu::always_inline]] inline void axis_cell(double p, int size, int& i0, int& i1, float& f) {
  const double c = std::clamp(p, 0.0, static_cast<double>(size - 1));
  i0 = static_cast<int>(c);
  i1 = std::min(i0 + 1, size - 1);
  f = static_cast<float>(c - i0);
}

// The same in float, for the march's hot loop: a view's sample positions
// need no more than float's 2^-12 voxel at 4096 voxels (exact at voxel
// centres, where the oracles of the tests sample).
[[gnu::always_inline]] inline void axis_cell(float p, int size, int& i0, int& i1, float& f) {
  const float c = std::min(std::max(p, 0.0f), static_cast<float>(size - 1));
  i0 = static_cast<int>(c);
  i1 = std::min(i0 + 1, size - 1);
  f = c - static_cast<float>(i0);
}

[[gnu::always_inline]] inline Cell locate(const Grid& g, float x, float y, float t) {
  Cell c{};
  axis_cell(x, g.w, c.x0, c.x1, c.fx);
  axis_cell(y, g.h, c.y0, c.y1, c.fy);
  axis_cell(t, g.d, c.t0, c.t1, c.ft);
  return c;
}

[[gnu::always_inline]] inline Cell locate(const Grid& g, const glm::dvec3& p) {
  Cell c{};
  axis_cell(p.x, g.w, c.x0, c.x1, c.fx);
  axis_cell(p.y, g.h, c.y0, c.y1, c.fy);
  axis_cell(p.z, g.d, c.t0, c.t1, c.ft);
  return c;
}

[[gnu::always_inline]] inline float lerp(float a, float b, float f) {
  return a + (b - a) * f;
}

struct Sample {
  float lum = 0;
  std::array<float, 3> rgb{};
};

// kRgb: channels >= 3, the first three interpolated; else channel 0.
template <bool kRgb>
[[gnu::always_inline]] inline Sample sample(const Grid& g, const Cell& c) {
  const std::size_t ch = static_cast<std::size_t>(g.channels);
  const std::size_t r0 = static_cast<std::size_t>(c.y0) * g.row;
  const std::size_t r1 = static_cast<std::size_t>(c.y1) * g.row;
  const std::size_t o00 = r0 + static_cast<std::size_t>(c.x0) * ch;
  const std::size_t o01 = r0 + static_cast<std::size_t>(c.x1) * ch;
  const std::size_t o10 = r1 + static_cast<std::size_t>(c.x0) * ch;
  const std::size_t o11 = r1 + static_cast<std::size_t>(c.x1) * ch;
  const std::uint8_t* f0 = g.frames[c.t0];
  const std::uint8_t* f1 = g.frames[c.t1];
  const auto channel = [&](std::size_t k) {
    const float a = lerp(lerp(f0[o00 + k], f0[o01 + k], c.fx), lerp(f0[o10 + k], f0[o11 + k], c.fx), c.fy);
    const float b = lerp(lerp(f1[o00 + k], f1[o01 + k], c.fx), lerp(f1[o10 + k], f1[o11 + k], c.fx), c.fy);
    return lerp(a, b, c.ft);
  };
  Sample s;
  if constexpr (kRgb) {
    s.rgb = {channel(0), channel(1), channel(2)};
    s.lum = 0.299f * s.rgb[0] + 0.587f * s.rgb[1] + 0.114f * s.rgb[2];
  } else {
    s.lum = channel(0);
    s.rgb = {s.lum, s.lum, s.lum};
  }
  return s;
}

std::uint8_t to_byte(double value) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
}

struct Ray {
  glm::dvec3 o{0};
  glm::dvec3 d{0};
  double anchor = 0;  // parameter of the plane through voxel (0, 0, 0): samples at anchor + k * step
  int k0 = 0;         // first and last sample inside the box
  int k1 = -1;
  [[nodiscard]] double param(int k, double step) const { return anchor + k * step; }
};

// Per-render state shared by all threads (read-only while rendering).
class Caster {
 public:
  Caster(const VolumeView& volume, const BrickMap* bricks, const ViewSettings& settings, int width, int height)
      : s_(settings),
        bricks_(bricks),
        window_(threshold_window(settings)),
        geometry_(view_geometry(settings.camera, volume.width, volume.height, volume.depth, width, height)) {
    grid_ = {volume.frames, volume.row_bytes, volume.channels, volume.width, volume.height, volume.depth};
    lo_ = glm::dvec3(-0.5);
    hi_ = glm::dvec3(volume.width, volume.height, volume.depth) - 0.5;
    build_tables();
    if (bricks_ != nullptr) build_static_skip();
  }

  template <bool kRgb>
  void render_row(int j, std::uint8_t* row) const {
    for (int i = 0; i < geometry_.width; ++i) {
      std::uint8_t* px = row + 3 * static_cast<std::size_t>(i);
      px[0] = s_.background[0];
      px[1] = s_.background[1];
      px[2] = s_.background[2];
      Ray ray;
      if (!make_ray(i, j, ray)) continue;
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

  [[nodiscard]] const ViewGeometry& geometry() const { return geometry_; }

 private:
  void build_tables() {
    const TransferFunction& tf = s_.transfer;
    int nonzero = 0;
    prefix_[0] = 0;
    for (int v = 0; v < 256; ++v) {
      double opacity = 0;
      if (v >= tf.opacity_low) {
        opacity = v >= tf.opacity_high ? tf.opacity_max
                                       : tf.opacity_max * (v - tf.opacity_low) / (tf.opacity_high - tf.opacity_low);
      }
      alpha_[static_cast<std::size_t>(v)] = static_cast<float>(1.0 - std::pow(1.0 - opacity, s_.step));
      if (alpha_[static_cast<std::size_t>(v)] > 0) ++nonzero;
      prefix_[static_cast<std::size_t>(v) + 1] = nonzero;
      for (std::size_t c = 0; c < 3; ++c) {
        ramp_[static_cast<std::size_t>(v)][c] =
            static_cast<float>(tf.color_low[c] + (tf.color_high[c] - tf.color_low[c]) * v / 255.0);
      }
    }
  }

  // Bricks no sample of which can contribute whatever the ray has seen.
  void build_static_skip() {
    static_skip_.assign(bricks_->size(), 0);
    for (std::size_t b = 0; b < bricks_->size(); ++b) {
      double lo = std::max<double>(bricks_->min(static_cast<int>(b)), window_.low);
      const double hi = std::min<double>(bricks_->max(static_cast<int>(b)), window_.high);
      if (s_.mode == ViewMode::Iso) lo = std::max(lo, s_.iso);
      bool skip = lo > hi + kMargin;
      if (!skip && s_.mode == ViewMode::Composite) {
        const int a = std::clamp(static_cast<int>(std::floor(lo)) - 1, 0, 255);
        const int z = std::clamp(static_cast<int>(std::ceil(hi)) + 1, 0, 255);
        skip = prefix_[static_cast<std::size_t>(z) + 1] == prefix_[static_cast<std::size_t>(a)];
      }
      static_skip_[b] = skip ? 1 : 0;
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
    return ray.k0 <= ray.k1;
  }

  [[nodiscard]] glm::dvec3 point(const Ray& ray, int k) const { return ray.o + ray.param(k, s_.step) * ray.d; }
  [[nodiscard]] int brick_of(const Ray& ray, int k) const {
    const Cell c = locate(grid_, point(ray, k));
    return bricks_->index(c.x0, c.y0, c.t0);
  }

  // The first sample after k that is not in brick `b` (k is in it).
  [[nodiscard]] int skip_brick(const Ray& ray, int k, int b) const {
    const Cell c = locate(grid_, point(ray, k));
    double exit = kInf;
    const int starts[3] = {c.x0 >> BrickMap::kShift, c.y0 >> BrickMap::kShift, c.t0 >> BrickMap::kShift};
    const int counts[3] = {bricks_->count_x(), bricks_->count_y(), bricks_->count_t()};
    for (int a = 0; a < 3; ++a) {
      if (ray.d[a] > 0 && starts[a] + 1 < counts[a]) {
        exit = std::min(exit, ((starts[a] + 1) * BrickMap::kSize - ray.o[a]) / ray.d[a]);
      } else if (ray.d[a] < 0 && starts[a] > 0) {
        exit = std::min(exit, (starts[a] * BrickMap::kSize - ray.o[a]) / ray.d[a]);
      }
    }
    if (exit == kInf) return ray.k1 + 1;
    const double next = std::ceil((exit - ray.anchor) / s_.step);
    int n = next > ray.k1 ? ray.k1 + 1 : std::max(k + 1, static_cast<int>(next));
    // Rounding: never skip a sample of another brick, never stop inside this one.
    while (n - 1 > k && brick_of(ray, n - 1) != b) --n;
    while (n <= ray.k1 && brick_of(ray, n) == b) ++n;
    return n;
  }

  // Walks the samples of `ray`; skip(b) says brick b may be jumped over,
  // visit(k, cell) returns false to stop.
  template <class Skip, class Visit>
  void march(const Ray& ray, Skip&& skip, Visit&& visit) const {
    // Sample k at base + k * delta, in float (see locate's float form).
    const glm::dvec3 base = ray.o + ray.anchor * ray.d;
    const glm::dvec3 delta = s_.step * ray.d;
    const float bx = static_cast<float>(base.x), by = static_cast<float>(base.y), bt = static_cast<float>(base.z);
    const float dx = static_cast<float>(delta.x), dy = static_cast<float>(delta.y), dt = static_cast<float>(delta.z);
    for (int k = ray.k0; k <= ray.k1;) {
      const auto fk = static_cast<float>(k);
      const Cell cell = locate(grid_, bx + fk * dx, by + fk * dy, bt + fk * dt);
      if (bricks_ != nullptr) {
        const int b = bricks_->index(cell.x0, cell.y0, cell.t0);
        if (static_skip_[static_cast<std::size_t>(b)] != 0 || skip(b)) {
          k = skip_brick(ray, k, b);
          continue;
        }
      }
      if (!visit(k, cell)) return;
      ++k;
    }
  }

  static int lut_index(float lum) { return std::clamp(static_cast<int>(std::lrint(lum)), 0, 255); }

  template <bool kRgb>
  void composite(const Ray& ray, std::uint8_t* px) const {
    std::array<float, 3> acc{0, 0, 0};
    float acc_a = 0;
    const bool own_colour = kRgb && s_.color;
    march(
        ray, [](int) { return false; },
        [&](int, const Cell& cell) {
          const Sample v = sample<kRgb>(grid_, cell);
          if (!window_.contains(v.lum)) return true;
          const std::size_t idx = static_cast<std::size_t>(lut_index(v.lum));
          const float a = alpha_[idx];
          if (a <= 0) return true;
          const float weight = (1 - acc_a) * a;
          for (std::size_t c = 0; c < 3; ++c) acc[c] += weight * (own_colour ? v.rgb[c] : ramp_[idx][c]);
          acc_a += weight;
          return acc_a < kOpaque;
        });
    for (std::size_t c = 0; c < 3; ++c) px[c] = to_byte(acc[c] + (1 - acc_a) * s_.background[c]);
  }

  template <bool kRgb, bool kMax>
  void extremum(const Ray& ray, std::uint8_t* px) const {
    const bool per_channel = kRgb && s_.color;
    const float start = kMax ? -1.0f : 256.0f;
    std::array<float, 3> best{start, start, start};
    float best_lum = start;
    bool found = false;
    march(
        ray,
        [&](int b) {
          if (!found || per_channel) return false;
          return kMax ? bricks_->max(b) + kMargin < best_lum : bricks_->min(b) - kMargin > best_lum;
        },
        [&](int, const Cell& cell) {
          const Sample v = sample<kRgb>(grid_, cell);
          if (!window_.contains(v.lum)) return true;
          found = true;
          if (per_channel) {
            for (std::size_t c = 0; c < 3; ++c)
              best[c] = kMax ? std::max(best[c], v.rgb[c]) : std::min(best[c], v.rgb[c]);
          } else {
            best_lum = kMax ? std::max(best_lum, v.lum) : std::min(best_lum, v.lum);
          }
          return true;
        });
    if (!found) return;
    for (std::size_t c = 0; c < 3; ++c) px[c] = to_byte(per_channel ? best[c] : best_lum);
  }

  template <bool kRgb>
  void iso(const Ray& ray, std::uint8_t* px) const {
    int hit = ray.k1 + 1;
    march(
        ray, [](int) { return false; },
        [&](int k, const Cell& cell) {
          const Sample v = sample<kRgb>(grid_, cell);
          if (v.lum < s_.iso || !window_.contains(v.lum)) return true;
          hit = k;
          return false;
        });
    if (hit > ray.k1) return;
    // Refine between the previous sample (recomputed: skipping must not matter) and the hit.
    double s = ray.param(hit, s_.step);
    const float now = sample<kRgb>(grid_, locate(grid_, point(ray, hit))).lum;
    if (hit > ray.k0) {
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

  const ViewSettings& s_;
  const BrickMap* bricks_;
  ThresholdWindow window_;
  ViewGeometry geometry_;
  Grid grid_;
  glm::dvec3 lo_{0};
  glm::dvec3 hi_{0};
  std::array<float, 256> alpha_{};
  std::array<int, 257> prefix_{};  // nonzero alphas below each index
  std::array<std::array<float, 3>, 256> ramp_{};
  std::vector<std::uint8_t> static_skip_;
};

Result<void> render_impl(const VolumeView& volume, const BrickMap* bricks, const ViewSettings& settings, Image& out) {
  STFX_TRY(check_view_settings(settings));
  if (volume.width <= 0 || volume.height <= 0 || volume.depth <= 0 || volume.frames == nullptr) {
    return bad_input("volume view: the volume is empty");
  }
  if (volume.channels < 1 || volume.channels > 4) {
    return bad_input("volume view: volumes of 1 to 4 channels only (got " + std::to_string(volume.channels) + ")");
  }
  const int width = settings.width > 0 ? settings.width : volume.width;
  const int height = settings.height > 0 ? settings.height : volume.height;
  out.allocate({width, height, 3});
  const Caster caster(volume, bricks, settings, width, height);
  const bool rgb = volume.channels >= 3;
#pragma omp parallel for schedule(dynamic, 1) num_threads(thread_count(settings.threads))
  for (int j = 0; j < height; ++j) {
    if (rgb) {
      caster.render_row<true>(j, out.row(j));
    } else {
      caster.render_row<false>(j, out.row(j));
    }
  }
  draw_view_segments(caster.geometry(), view_segments(settings, volume.width, volume.height, volume.depth), out);
  return {};
}

}  // namespace

BrickMap::BrickMap(const VolumeView& volume, int threads)
    : nx_((volume.width + kSize - 1) >> kShift),
      ny_((volume.height + kSize - 1) >> kShift),
      nt_((volume.depth + kSize - 1) >> kShift) {
  const std::size_t count =
      static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) * static_cast<std::size_t>(nt_);
  min_.assign(count, 0);
  max_.assign(count, 0);
  const std::size_t ch = static_cast<std::size_t>(volume.channels);
#pragma omp parallel for schedule(dynamic, 1) num_threads(thread_count(threads))
  for (int b = 0; b < static_cast<int>(count); ++b) {
    const int bx = b % nx_;
    const int by = (b / nx_) % ny_;
    const int bt = b / (nx_ * ny_);
    float lo = 256;
    float hi = -1;
    const int x_end = std::min(bx * kSize + kSize, volume.width - 1);
    const int y_end = std::min(by * kSize + kSize, volume.height - 1);
    const int t_end = std::min(bt * kSize + kSize, volume.depth - 1);
    for (int t = bt * kSize; t <= t_end; ++t) {
      for (int y = by * kSize; y <= y_end; ++y) {
        const std::uint8_t* row = volume.frames[t] + static_cast<std::size_t>(y) * volume.row_bytes;
        for (int x = bx * kSize; x <= x_end; ++x) {
          const float lum = voxel_luminance(row + static_cast<std::size_t>(x) * ch, volume.channels);
          lo = std::min(lo, lum);
          hi = std::max(hi, lum);
        }
      }
    }
    min_[static_cast<std::size_t>(b)] = lo;
    max_[static_cast<std::size_t>(b)] = hi;
  }
}

SoftwareVolumeViewer::SoftwareVolumeViewer(const VolumeView& volume, int threads)
    : volume_(volume), bricks_(volume, threads) {}

Result<void> SoftwareVolumeViewer::render(const ViewSettings& settings, Image& out) const {
  return render_impl(volume_, settings.skip_empty ? &bricks_ : nullptr, settings, out);
}

Result<void> render_view(const VolumeView& volume, const ViewSettings& settings, Image& out) {
  if (!settings.skip_empty || volume.frames == nullptr || volume.depth <= 0) {
    return render_impl(volume, nullptr, settings, out);
  }
  const BrickMap bricks(volume, settings.threads);
  return render_impl(volume, &bricks, settings, out);
}

}  // namespace stfx
