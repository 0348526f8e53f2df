#include "live/visitor_effect.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace stfx {
namespace {

// Opacities under this are 0: the exponential heal ends, and the place is the
// newest frame bit for bit again (a rounds to 0 of 256 well before).
constexpr float kGone = 1.0f / 1024.0f;

// A visitor not seen for this long is forgotten by the freeze clocks.
constexpr double kClockTimeout = 1.0;

// How far an opacity moves toward its target in one step: `sink` of the way
// while rising (attack), `heal` while falling (relax); a falling one that
// nears 0 is 0.
float eased(float a, float target, double sink, double heal) {
  a = static_cast<float>(a + (target - a) * (target > a ? sink : heal));
  return target == 0.0f && a < kGone ? 0.0f : a;
}

int history_frames(const VisitorEffectConfig& config, int step) {
  return config.mode == VisitorMode::Echo ? config.copies * config.spacing * std::max(1, step) + 1 : 0;
}

}  // namespace

std::uint64_t VisitorEffect::bytes_needed(const VisitorEffectConfig& config, int width, int height, int step) {
  const int divisor = std::max(1, config.field_divisor);
  const auto pixels = static_cast<std::uint64_t>(std::max(0, width)) * static_cast<std::uint64_t>(std::max(0, height));
  const auto cells = static_cast<std::uint64_t>((width + divisor - 1) / divisor) *
                     static_cast<std::uint64_t>((height + divisor - 1) / divisor);
  std::uint64_t bytes = pixels * 3 + cells * (4 * 4 + 8 + 2);
  if (config.mode == VisitorMode::Echo) {
    bytes += pixels * sizeof(float);
    bytes += static_cast<std::uint64_t>(history_frames(config, step)) * PresenceSnapshot::kMaxVisitors * sizeof(Box);
  }
  return bytes;
}

Result<std::unique_ptr<VisitorEffect>> VisitorEffect::create(const VisitorEffectConfig& config, int width, int height,
                                                             int capacity, int step) {
  if (config.field_divisor < 1) return bad_input("visitors.field_divisor must be at least 1");
  if (config.copies < 1 || config.spacing < 1) return bad_input("visitors.copies and spacing must be at least 1");
  if (config.mode == VisitorMode::Echo && config.copies * config.spacing > capacity - 1) {
    return bad_input("visitors: copies * spacing = " + std::to_string(config.copies * config.spacing) +
                     " frames does not fit the " + std::to_string(capacity) + "-frame buffer (expected at most " +
                     std::to_string(capacity - 1) + ")");
  }
  auto effect = std::make_unique<VisitorEffect>();
  VisitorEffect& e = *effect;
  e.config_ = config;
  e.width_ = width;
  e.height_ = height;
  e.capacity_ = capacity;
  e.step_ = std::max(1, step);
  e.divisor_ = config.field_divisor;
  e.field_w_ = (width + e.divisor_ - 1) / e.divisor_;
  e.field_h_ = (height + e.divisor_ - 1) / e.divisor_;
  const auto cells = static_cast<std::size_t>(e.field_w_) * e.field_h_;
  e.alpha_.assign(cells, 0.0f);
  e.target_.assign(cells, 0.0f);
  e.cell_delay_.assign(cells, 0.0f);
  e.hold_until_.assign(cells, 0.0);
  e.covered_.assign(cells, 0);
  e.guard_.assign(cells, 0);
  e.shown_.assign(cells, 0.0f);
  e.row_peak_.assign(static_cast<std::size_t>(e.field_h_), 0.0f);
  e.columns_ = cell_columns(width, e.divisor_, e.field_w_);
  e.layer_.allocate({width, height, ColourModel::Rgb});
  if (config.mode == VisitorMode::Echo) {
    e.delays_.assign(static_cast<std::size_t>(width) * height, 0.0f);
    const int frames = history_frames(config, e.step_);
    e.history_.resize(static_cast<std::size_t>(frames) * PresenceSnapshot::kMaxVisitors);
    e.history_count_.assign(static_cast<std::size_t>(frames), 0);
  }
  e.max_threads_ = std::max(1, omp_get_max_threads());
  return effect;
}

void VisitorEffect::reset() {
  std::fill(alpha_.begin(), alpha_.end(), 0.0f);
  std::fill(shown_.begin(), shown_.end(), 0.0f);
  std::fill(row_peak_.begin(), row_peak_.end(), 0.0f);
  std::fill(cell_delay_.begin(), cell_delay_.end(), 0.0f);
  std::fill(hold_until_.begin(), hold_until_.end(), 0.0);
  clocks_ = {};
  plate_valid_ = false;
  history_head_ = 0;
  history_filled_ = 0;
}

double* VisitorEffect::param(const std::string& name) {
  if (name == "attack") return &config_.attack;
  if (name == "relax") return &config_.relax;
  if (name == "hold") return &config_.hold;
  return nullptr;
}

VisitorEffect::Box VisitorEffect::footprint(const Visitor& v) const {
  const double w = v.width > 0.0f ? static_cast<double>(v.width) * width_ : config_.size * width_;
  const double h = v.height > 0.0f ? static_cast<double>(v.height) * height_ : config_.size * config_.aspect * width_;
  const double grow = config_.margin * width_;
  const double cx = static_cast<double>(v.x) * width_;
  const double cy = static_cast<double>(v.y) * height_;
  return {cx - w / 2 - grow, cy - h / 2 - grow, cx + w / 2 + grow, cy + h / 2 + grow};
}

void VisitorEffect::cells_of(const Box& box, int& cx0, int& cy0, int& cx1, int& cy1) const {
  // Cell c's centre is at (c + 0.5) * divisor: inside when x0 <= centre < x1.
  // Clamped as doubles first: a position far outside (or not a number, from
  // a misbehaving presence source) must not overflow the conversion.
  auto first = [this](double edge, int cells) {
    const double c = std::ceil(edge / divisor_ - 0.5);
    if (!(c > 0.0)) return 0;
    return c >= cells ? cells : static_cast<int>(c);
  };
  cx0 = first(box.x0, field_w_);
  cx1 = first(box.x1, field_w_);
  cy0 = first(box.y0, field_h_);
  cy1 = first(box.y1, field_h_);
}

void VisitorEffect::mark_covered(const PresenceSnapshot& presence) {
  // The guard (the footprints' cells grown by one) keeps remove's plate
  // from following the live image next to a visitor; no other mode reads it.
  const bool guarded = config_.mode == VisitorMode::Remove;
  std::fill(covered_.begin(), covered_.end(), 0);
  if (guarded) std::fill(guard_.begin(), guard_.end(), 0);
  const auto mark = [this](std::vector<std::uint8_t>& cells, int cx0, int cy0, int cx1, int cy1) {
    for (int cy = cy0; cy < cy1; ++cy) {
      std::fill_n(cells.begin() + static_cast<std::ptrdiff_t>(cy) * field_w_ + cx0, cx1 - cx0, 1);
    }
  };
  for (std::size_t k = 0; k < presence.count; ++k) {
    int cx0 = 0, cy0 = 0, cx1 = 0, cy1 = 0;
    cells_of(footprint(presence.visitors[k]), cx0, cy0, cx1, cy1);
    if (cx0 >= cx1 || cy0 >= cy1) continue;
    mark(covered_, cx0, cy0, cx1, cy1);
    if (guarded) {
      mark(guard_, std::max(0, cx0 - 1), std::max(0, cy0 - 1), std::min(field_w_, cx1 + 1),
           std::min(field_h_, cy1 + 1));
    }
  }
}

// freeze: the statues due now, copied from the newest frame.
void VisitorEffect::take_statues(const RenderContext& ctx, const Frame& live) {
  const double now = ctx.scene_time;
  for (Clock& clock : clocks_) {
    if (clock.used && now - clock.last_seen > kClockTimeout) clock = {};
  }
  for (std::size_t k = 0; k < ctx.presence.count; ++k) {
    const Visitor& v = ctx.presence.visitors[k];
    Clock* clock = nullptr;
    for (Clock& c : clocks_) {
      if (c.used && c.id == v.id) clock = &c;
    }
    if (clock == nullptr) {
      for (Clock& c : clocks_) {
        if (!c.used) {
          clock = &c;
          break;
        }
      }
      if (clock == nullptr) continue;  // kMaxVisitors clocks: as many as a snapshot holds
      *clock = Clock{v.id, true, now, now + config_.after};
    }
    clock->last_seen = now;
    if (now < clock->next_statue) continue;
    clock->next_statue = config_.every > 0.0 ? now + config_.every : kNever;
    const Box box = footprint(v);
    int cx0 = 0, cy0 = 0, cx1 = 0, cy1 = 0;
    cells_of(box, cx0, cy0, cx1, cy1);
    if (cx0 >= cx1 || cy0 >= cy1) continue;
    for (int cy = cy0; cy < cy1; ++cy) {
      for (int cx = cx0; cx < cx1; ++cx) {
        const std::size_t i = static_cast<std::size_t>(cy) * field_w_ + cx;
        alpha_[i] = 1.0f;
        hold_until_[i] = now + config_.hold;
      }
    }
    // The pixels the bilinear opacity reaches: the cells' centres and up to
    // one cell beyond them.
    const int x0 = std::max(0, (cx0 - 1) * divisor_ + divisor_ / 2);
    const int x1 = std::min(width_, (cx1 + 1) * divisor_ - divisor_ / 2 + 1);
    const int y0 = std::max(0, (cy0 - 1) * divisor_ + divisor_ / 2);
    const int y1 = std::min(height_, (cy1 + 1) * divisor_ - divisor_ / 2 + 1);
    for (int y = y0; y < y1; ++y) {
      std::memcpy(layer_.planes[0].row(y) + static_cast<std::size_t>(x0) * 3,
                  live.planes[0].row(y) + static_cast<std::size_t>(x0) * 3, static_cast<std::size_t>(x1 - x0) * 3);
    }
  }
}

void VisitorEffect::step_freeze(double now, double dt) {
  const double heal = heal_rate(dt);
  for (std::size_t i = 0; i < alpha_.size(); ++i) {
    float& a = alpha_[i];
    if (a > 0.0f && now >= hold_until_[i]) a = eased(a, 0.0f, 0.0, heal);
    shown_[i] = covered_[i] != 0 ? 0.0f : a;
  }
}

void VisitorEffect::step_echo(const PresenceSnapshot& presence, double dt) {
  // This frame's footprints join the history.
  const int frames = static_cast<int>(history_count_.size());
  history_head_ = (history_head_ + 1) % frames;
  history_filled_ = std::min(history_filled_ + 1, frames);
  const auto slot = static_cast<std::size_t>(history_head_);
  history_count_[slot] = static_cast<int>(presence.count);
  for (std::size_t k = 0; k < presence.count; ++k) {
    history_[slot * PresenceSnapshot::kMaxVisitors + k] = footprint(presence.visitors[k]);
  }
  std::fill(target_.begin(), target_.end(), 0.0f);
  // A place no copy holds keeps the image it showed while it fades.
  const auto older = static_cast<float>(1.0 / step_);
  const auto top = static_cast<float>(capacity_ - 1);
  for (float& d : cell_delay_) d = std::min(d + older, top);
  const int copies = config_.copies;
  for (int j = copies; j >= 1; --j) {  // the oldest first: newer copies lie over it
    const int lag = j * config_.spacing * step_;
    if (lag >= history_filled_) continue;
    const auto at = static_cast<std::size_t>((history_head_ - lag + frames) % frames);
    const auto opacity = static_cast<float>(copies + 1 - j) / static_cast<float>(copies + 1);
    const auto delay = static_cast<float>(j * config_.spacing);
    for (int k = 0; k < history_count_[at]; ++k) {
      int cx0 = 0, cy0 = 0, cx1 = 0, cy1 = 0;
      cells_of(history_[at * PresenceSnapshot::kMaxVisitors + static_cast<std::size_t>(k)], cx0, cy0, cx1, cy1);
      for (int cy = cy0; cy < cy1; ++cy) {
        for (int cx = cx0; cx < cx1; ++cx) {
          const std::size_t i = static_cast<std::size_t>(cy) * field_w_ + cx;
          target_[i] = opacity;
          cell_delay_[i] = delay;
        }
      }
    }
  }
  const double sink = sink_rate(dt);
  const double heal = heal_rate(dt);
  for (std::size_t i = 0; i < alpha_.size(); ++i) {
    alpha_[i] = eased(alpha_[i], target_[i], sink, heal);
    shown_[i] = covered_[i] != 0 ? 0.0f : alpha_[i];
  }
}

double VisitorEffect::sink_rate(double dt) const {
  return config_.attack > 0.0 ? 1.0 - std::exp(-dt / config_.attack) : 1.0;
}

double VisitorEffect::heal_rate(double dt) const {
  return config_.relax > 0.0 ? 1.0 - std::exp(-dt / config_.relax) : 1.0;
}

void VisitorEffect::step_remove(double dt) {
  const double sink = sink_rate(dt);
  const double heal = heal_rate(dt);
  for (std::size_t i = 0; i < alpha_.size(); ++i) {
    alpha_[i] = eased(alpha_[i], covered_[i] != 0 ? 1.0f : 0.0f, sink, heal);
    shown_[i] = alpha_[i];
  }
}

// The layer's share of a pixel: the opacity a (1/256) times the key, which
// keeps the layer only where it differs from the live pixel: 0 under `key`
// levels (the largest channel difference), all of a from twice that.
inline int keyed(int a, const std::uint8_t* live, const std::uint8_t* layer, int key) {
  if (key <= 0) return a;
  int d = 0;
  for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int{live[c]} - int{layer[c]}));
  if (d >= 2 * key) return a;
  if (d <= key) return 0;
  return (a * (d - key) + key / 2) / key;
}

// A plate pixel moves toward the live one by `rate` (1/256) of the way, at
// least a level a frame, so it reaches it exactly.
inline void ease_plate(std::uint8_t* plate, const std::uint8_t* live, int rate) {
  for (int c = 0; c < 3; ++c) {
    const int diff = int{live[c]} - int{plate[c]};
    if (diff == 0) continue;
    int step = (diff * rate) / 256;
    if (step == 0) step = diff > 0 ? 1 : -1;
    plate[c] = static_cast<std::uint8_t>(plate[c] + step);
  }
}

// out = out (256 - a') + layer a', rounded, a' the keyed bilinear opacity;
// rows every cell of whose field rows is 0 stay the newest frame. With a
// plate rate >= 0 (remove), the plate first follows the newest frame
// wherever no footprint's guard covers it: exactly where the opacity is 0,
// easing at that rate where a place still heals (so a wrong plate, e.g. a
// visitor there since the first frame, heals too).
void VisitorEffect::blend(Frame& out, int threads, int plate_rate) {
  for (int cy = 0; cy < field_h_; ++cy) {
    const float* row = shown_.data() + static_cast<std::size_t>(cy) * field_w_;
    row_peak_[static_cast<std::size_t>(cy)] = *std::max_element(row, row + field_w_);
  }
  std::uint8_t* layer = layer_.planes[0].pixels.data();
  const bool update_plate = plate_rate >= 0;
  const int key = config_.key;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (int y = 0; y < height_; ++y) {
    const auto [y0, y1, ay] = cell_row(y, divisor_, field_h_);
    const std::size_t row_start = static_cast<std::size_t>(y) * width_ * 3;
    std::uint8_t* o = out.planes[0].pixels.data() + row_start;
    std::uint8_t* l = layer + row_start;
    const std::uint8_t* guard =
        guard_.data() + static_cast<std::size_t>(std::min(y / divisor_, field_h_ - 1)) * field_w_;
    const bool quiet =
        row_peak_[static_cast<std::size_t>(y0)] == 0.0f && row_peak_[static_cast<std::size_t>(y1)] == 0.0f;
    if (quiet && !update_plate) continue;
    const float* top = shown_.data() + static_cast<std::size_t>(y0) * field_w_;
    const float* bottom = shown_.data() + static_cast<std::size_t>(y1) * field_w_;
    for (int x = 0; x < width_; ++x) {
      int a = 0;
      if (!quiet) {
        const int c0 = columns_.cell[static_cast<std::size_t>(x)];
        const int c1 = std::min(c0 + 1, field_w_ - 1);
        const float ax = columns_.weight[static_cast<std::size_t>(x)];
        const float t = top[c0] + (top[c1] - top[c0]) * ax;
        const float b = bottom[c0] + (bottom[c1] - bottom[c0]) * ax;
        // Clamped to [0, 1] first: never negative, so + 0.5 and truncation round.
        const float share = std::clamp(t + (b - t) * ay, 0.0f, 1.0f) * 256.0f;
        a = static_cast<int>(share + 0.5f);  // NOLINT(bugprone-incorrect-roundings)
      }
      std::uint8_t* px = o + static_cast<std::size_t>(x) * 3;
      std::uint8_t* lx = l + static_cast<std::size_t>(x) * 3;
      if (update_plate && guard[std::min(x / divisor_, field_w_ - 1)] == 0) {
        if (a == 0) {
          std::memcpy(lx, px, 3);
          continue;
        }
        ease_plate(lx, px, plate_rate);
      }
      a = keyed(a, px, lx, key);
      if (a == 0) continue;
      for (int c = 0; c < 3; ++c) px[c] = static_cast<std::uint8_t>((px[c] * (256 - a) + lx[c] * a + 128) >> 8);
    }
  }
}

Result<void> VisitorEffect::render(const RenderContext& ctx, Frame& out) {
  const int threads = std::min(ctx.threads, max_threads_);
  mark_covered(ctx.presence);
  switch (config_.mode) {
    case VisitorMode::Freeze:
      STFX_TRY(ctx.renderer.copy_newest(out.planes[0]));
      take_statues(ctx, out);
      step_freeze(ctx.scene_time, ctx.dt);
      blend(out, threads, -1);
      return {};
    case VisitorMode::Echo: {
      step_echo(ctx.presence, ctx.dt);
      for (int y = 0; y < height_; ++y) {
        const float* cells =
            cell_delay_.data() + static_cast<std::size_t>(std::min(y / divisor_, field_h_ - 1)) * field_w_;
        float* row = delays_.data() + static_cast<std::size_t>(y) * width_;
        for (int x = 0; x < width_; ++x) row[x] = cells[std::min(x / divisor_, field_w_ - 1)];
      }
      STFX_TRY(ctx.renderer.sample_delays({delays_.data(), 1.0f, 0.0f, 1, ctx.threads}, layer_.planes[0]));
      STFX_TRY(ctx.renderer.copy_newest(out.planes[0]));
      blend(out, threads, -1);
      return {};
    }
    case VisitorMode::Remove:
      STFX_TRY(ctx.renderer.copy_newest(out.planes[0]));
      if (!plate_valid_) {
        layer_.planes[0].pixels = out.planes[0].pixels;  // same size: a copy, no allocation
        plate_valid_ = true;
      }
      step_remove(ctx.dt);
      blend(out, threads, static_cast<int>(std::lround(256.0 * heal_rate(ctx.dt))));
      return {};
  }
  return {};
}

double VisitorEffect::opacity_at(double x, double y) const {
  return cell_field_at(shown_, field_w_, field_h_, divisor_, width_, height_, x, y);
}

}  // namespace stfx
