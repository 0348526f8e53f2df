#include "live/liquid_time.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace stfx {

Result<std::unique_ptr<LiquidTimeEffect>> LiquidTimeEffect::create(const LiquidConfig& config, int width, int height,
                                                                   int capacity) {
  auto effect = std::make_unique<LiquidTimeEffect>();
  LiquidTimeEffect& e = *effect;
  e.falloff_ = config.falloff;
  if (config.field_divisor < 1) return bad_input("liquid.field_divisor must be at least 1");
  e.width_ = width;
  e.height_ = height;
  e.capacity_ = capacity;
  e.divisor_ = config.field_divisor;
  e.field_w_ = (width + e.divisor_ - 1) / e.divisor_;
  e.field_h_ = (height + e.divisor_ - 1) / e.divisor_;
  e.depth_ = config.depth;
  e.radius_ = config.radius;
  e.attack_ = config.attack;
  e.relax_ = config.relax;
  e.diffusion_ = config.diffusion;
  e.ripple_ = config.ripple;
  e.shutter_ = std::max(1, config.shutter);
  const auto cells = static_cast<std::size_t>(e.field_w_) * e.field_h_;
  e.field_.assign(cells, 0.0f);
  e.velocity_.assign(cells, 0.0f);
  e.surface_.assign(cells, 0.0f);
  e.before_.assign(cells, 0.0f);
  e.shown_.assign(cells, 0.0f);
  e.scratch_.assign(cells, 0.0f);
  e.columns_ = cell_columns(width, e.divisor_, e.field_w_);
  e.max_threads_ = std::max(1, omp_get_max_threads());
  e.delays_.assign(static_cast<std::size_t>(width) * height, 0.0f);
  return effect;
}

void LiquidTimeEffect::reset() {
  std::fill(field_.begin(), field_.end(), 0.0f);
  std::fill(velocity_.begin(), velocity_.end(), 0.0f);
  std::fill(surface_.begin(), surface_.end(), 0.0f);
  std::fill(shown_.begin(), shown_.end(), 0.0f);
}

double* LiquidTimeEffect::param(const std::string& name) {
  if (name == "depth") return &depth_;
  if (name == "radius") return &radius_;
  if (name == "attack") return &attack_;
  if (name == "relax") return &relax_;
  return nullptr;
}

double LiquidTimeEffect::presence_at(const PresenceSnapshot& presence, double x, double y) const {
  double strongest = 0.0;
  const double reach = radius_ * width_;  // the radius is a fraction of the frame width
  if (!(reach > 0.0)) return 0.0;
  for (std::size_t k = 0; k < presence.count; ++k) {
    const Visitor& v = presence.visitors[k];
    const double r = std::hypot((x - v.x) * width_, (y - v.y) * height_) / reach;
    strongest = std::max(strongest, static_cast<double>(v.weight) * falloff_weight(falloff_, r));
  }
  return strongest;
}

void LiquidTimeEffect::step(const PresenceSnapshot& presence, double dt) {
  const double sink = attack_ > 0.0 ? 1.0 - std::exp(-dt / attack_) : 1.0;
  const double heal = relax_ > 0.0 ? 1.0 - std::exp(-dt / relax_) : 1.0;
  const double depth = std::clamp(depth_, 0.0, capacity_ - 1.0);
  if (ripple_ > 0.0) before_ = field_;  // same size: a copy, no allocation
  for (int cy = 0; cy < field_h_; ++cy) {
    const double y = (cy + 0.5) * divisor_ / height_;
    for (int cx = 0; cx < field_w_; ++cx) {
      const double x = (cx + 0.5) * divisor_ / width_;
      float& d = field_[static_cast<std::size_t>(cy) * field_w_ + cx];
      const double target = presence.count == 0 ? 0.0 : depth * presence_at(presence, x, y);
      const double rate = target > d ? sink : heal;
      d = static_cast<float>(d + (target - d) * rate);
    }
  }
  if (diffusion_ > 0.0 || ripple_ > 0.0) spread(dt, before_);
  // What is shown: D plus the ripple's surface, kept inside the buffer.
  const double top = capacity_ - 1.0;
  for (std::size_t i = 0; i < field_.size(); ++i) {
    const double shown = ripple_ > 0.0 ? field_[i] + surface_[i] : field_[i];
    shown_[i] = static_cast<float>(std::clamp(shown, 0.0, top));
  }
}

// Neighbour coupling. Diffusion blends each cell of D toward the mean of its
// four neighbours (rate per second, so frame-rate independent). Ripple is a
// separate damped wave R on the pond's surface, excited by the change of D
// (a visitor stepping in is a stone dropped in) and shown on top of D: it
// rings outward and dies away, so a visitor standing still still reaches
// `depth`. The wave is integrated in substeps short enough to stay stable
// (c dt < 0.5 cells) at any frame rate.
void LiquidTimeEffect::spread(double dt, const std::vector<float>& before) {
  const int w = field_w_;
  const int h = field_h_;
  if (diffusion_ > 0.0) {
    const double blend = 1.0 - std::exp(-dt * diffusion_ * 20.0);
    auto at = [&](int x, int y) {
      return field_[static_cast<std::size_t>(std::clamp(y, 0, h - 1)) * w + std::clamp(x, 0, w - 1)];
    };
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        const double mean = (at(x - 1, y) + at(x + 1, y) + at(x, y - 1) + at(x, y + 1)) * 0.25;
        scratch_[i] = static_cast<float>(field_[i] + (mean - field_[i]) * blend);
      }
    }
    field_.swap(scratch_);
  }
  if (ripple_ > 0.0) {
    constexpr double kSpeed = 12.0;   // cells per second
    constexpr double kDamping = 1.5;  // per second: rings fade within about 2 s
    const int substeps = std::max(1, static_cast<int>(std::ceil(kSpeed * dt / 0.5)));
    const double h_dt = dt / substeps;
    // The push: a share of how much D moved this step, as surface height.
    for (std::size_t i = 0; i < field_.size(); ++i)
      surface_[i] += static_cast<float>(ripple_ * (field_[i] - before[i]));
    auto at = [&](int x, int y) {
      return surface_[static_cast<std::size_t>(std::clamp(y, 0, h - 1)) * w + std::clamp(x, 0, w - 1)];
    };
    const double c2 = kSpeed * kSpeed;
    const double fade = std::exp(-kDamping * h_dt);
    for (int step = 0; step < substeps; ++step) {
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * w + x;
          const double lap = at(x - 1, y) + at(x + 1, y) + at(x, y - 1) + at(x, y + 1) - 4.0 * surface_[i];
          velocity_[i] = static_cast<float>((velocity_[i] + c2 * lap * h_dt) * fade);
        }
      }
      for (std::size_t i = 0; i < surface_.size(); ++i) {
        surface_[i] = static_cast<float>((surface_[i] + velocity_[i] * h_dt) * fade);
      }
    }
  }
}

double LiquidTimeEffect::delay_at(double x, double y) const {
  return cell_field_at(shown_, field_w_, field_h_, divisor_, width_, height_, x, y);
}

Result<void> LiquidTimeEffect::render(const RenderContext& ctx, Frame& out) {
  step(ctx.presence, ctx.dt);
  const int threads = std::min(ctx.threads, max_threads_);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (int y = 0; y < height_; ++y) {
    float* row = delays_.data() + static_cast<std::size_t>(y) * width_;
    const auto [y0, y1, ay] = cell_row(y, divisor_, field_h_);
    const float* top = shown_.data() + static_cast<std::size_t>(y0) * field_w_;
    const float* bottom = shown_.data() + static_cast<std::size_t>(y1) * field_w_;
    for (int x = 0; x < width_; ++x) {
      const int c0 = columns_.cell[static_cast<std::size_t>(x)];
      const int c1 = std::min(c0 + 1, field_w_ - 1);
      const float ax = columns_.weight[static_cast<std::size_t>(x)];
      const float t = top[c0] + (top[c1] - top[c0]) * ax;
      const float b = bottom[c0] + (bottom[c1] - bottom[c0]) * ax;
      row[x] = t + (b - t) * ay;
    }
  }
  return ctx.renderer.sample_delays({delays_.data(), 1.0f, 0.0f, shutter_, ctx.threads}, out.planes[0]);
}

}  // namespace stfx
