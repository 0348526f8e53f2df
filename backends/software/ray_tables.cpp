#include "software/ray_tables.h"

#include <algorithm>
#include <cmath>

namespace stfx::ray {

void ViewTables::build_tables() {
  const TransferFunction& tf = settings_.transfer;
  int nonzero = 0;
  prefix[0] = 0;
  for (int v = 0; v < 256; ++v) {
    double opacity = 0;
    if (v >= tf.opacity_low) {
      opacity = v >= tf.opacity_high ? tf.opacity_max
                                     : tf.opacity_max * (v - tf.opacity_low) / (tf.opacity_high - tf.opacity_low);
    }
    alpha[static_cast<std::size_t>(v)] = static_cast<float>(1.0 - std::pow(1.0 - opacity, settings_.step));
    if (alpha[static_cast<std::size_t>(v)] > 0) ++nonzero;
    prefix[static_cast<std::size_t>(v) + 1] = nonzero;
    for (std::size_t c = 0; c < 3; ++c) {
      ramp[static_cast<std::size_t>(v)][c] =
          static_cast<float>(tf.color_low[c] + (tf.color_high[c] - tf.color_low[c]) * v / 255.0);
    }
    ramp[static_cast<std::size_t>(v)][3] = 1;
    keep[static_cast<std::size_t>(v)] = 1 - alpha[static_cast<std::size_t>(v)];
    weighted[static_cast<std::size_t>(v)] = alpha[static_cast<std::size_t>(v)] * ramp[static_cast<std::size_t>(v)];
  }
  keep[kNothing] = 1;
  std::size_t clear = 0;
  while (clear < alpha.size() && alpha[clear] <= 0) ++clear;
  transparent_up_to = static_cast<int>(clear) - 1;
  weighted[kNothing] = Floats4{0, 0, 0, 0};
}

void ViewTables::build_float_window() {
  const float inf = std::numeric_limits<float>::infinity();
  if (window.empty()) {
    low = inf;
    high = -inf;
    return;
  }
  low = static_cast<float>(window.low);
  if (static_cast<double>(low) < window.low) low = std::nextafter(low, inf);
  high = static_cast<float>(window.high);
  if (static_cast<double>(high) > window.high) high = std::nextafter(high, -inf);
  window_all = low <= 0 && high >= 255;
}

// Whether no sample with a luminance in [min, max] can contribute,
// whatever the ray has seen.
bool ViewTables::skips_statically(float min, float max) const {
  double lo = std::max<double>(min, window.low);
  const double hi = std::min<double>(max, window.high);
  if (settings_.mode == ViewMode::Iso) lo = std::max(lo, settings_.iso);
  if (lo > hi + kMargin) return true;
  if (settings_.mode != ViewMode::Composite) return false;
  const int a = std::clamp(static_cast<int>(std::floor(lo)) - 1, 0, 255);
  const int z = std::clamp(static_cast<int>(std::ceil(hi)) + 1, 0, 255);
  return prefix[static_cast<std::size_t>(z) + 1] == prefix[static_cast<std::size_t>(a)];
}

// The bricks_ skipped statically, and for each the widest cube around it
// that is all skipped (radius, 0: the brick alone), for the march's jumps.
void ViewTables::build_static_skip() {
  const std::size_t count = bricks_->size();
  static_skip.assign(count, 0);
  cube_radius.assign(count, 0);
  for (std::size_t b = 0; b < count; ++b) {
    const int brick = static_cast<int>(b);
    if (!skips_statically(bricks_->min(brick), bricks_->max(brick))) continue;
    static_skip[b] = 1;
    int r = 0;
    while (r < BrickMap::kCubeRadii &&
           skips_statically(bricks_->cube_min(r + 1, brick), bricks_->cube_max(r + 1, brick))) {
      ++r;
    }
    cube_radius[b] = static_cast<std::uint8_t>(r);
  }
  build_run_radius();
}

// Per brick, how far a run through it may go: the radius of the widest
// cube around it holding no brick worth a jump (a jump, an unpredictable
// branch and a solve, costs about as much as sampling a brick: bricks_
// skipped alone are cheaper walked). Worth a jump: the centre of a cube of
// 3^3 bricks_ that is skipped statically, or, for MIP / MinIP, whose
// samples are skipped as soon as the ray has seen any sample (empty space).
void ViewTables::build_run_radius() {
  std::vector<std::uint8_t> worth(bricks_->size(), 0);
  for (int b = 0; b < static_cast<int>(bricks_->size()); ++b) {
    const float lo = bricks_->cube_min(1, b), hi = bricks_->cube_max(1, b);
    bool jump = skips_statically(lo, hi);
    if (settings_.mode == ViewMode::Mip) jump = jump || hi + kMargin < 0.5;
    if (settings_.mode == ViewMode::MinIp) jump = jump || lo - kMargin >= 254.5;
    worth[static_cast<std::size_t>(b)] = jump ? 1 : 0;
  }
  constexpr int kFar = 255;
  const std::vector<int> distance = bricks_->chessboard_distance(worth, kFar);
  run_radius.resize(distance.size());
  for (std::size_t b = 0; b < distance.size(); ++b) {
    run_radius[b] = static_cast<std::uint8_t>(std::clamp(distance[b] - 1, 0, kFar));
  }
}

// ContentDepth of the bricks_ that matter: composite and iso skip the
// bricks_ skipped statically; MIP / MinIP of a grey volume the bricks_ of
// its commonest constant value (empty space), whose samples are all
// exactly that value (a lerp of equal ends is the end): a ray that loses
// any of them starts from that value instead (seed). Only where there is
// something to clip.
void ViewTables::build_content_depth(int channels) {
  std::vector<std::uint8_t> walked(bricks_->size(), 1);
  const bool extremum = settings_.mode == ViewMode::Mip || settings_.mode == ViewMode::MinIp;
  if (extremum) {
    if (channels != 1) return;
    std::array<int, 256> constant{};
    for (int b = 0; b < static_cast<int>(bricks_->size()); ++b) {
      if (bricks_->min(b) == bricks_->max(b)) ++constant[static_cast<std::size_t>(bricks_->min(b))];
    }
    const auto commonest = std::max_element(constant.begin(), constant.end());
    if (*commonest == 0) return;
    seed = static_cast<float>(commonest - constant.begin());
    for (int b = 0; b < static_cast<int>(walked.size()); ++b) {
      if (bricks_->min(b) == seed && bricks_->max(b) == seed) walked[static_cast<std::size_t>(b)] = 0;
    }
  } else {
    for (std::size_t b = 0; b < walked.size(); ++b) walked[b] = static_skip[b] == 0 ? 1 : 0;
  }
  if (std::find(walked.begin(), walked.end(), 0) == walked.end()) return;
  content = ContentDepth(geometry_, *bricks_, walked);
  clip_to_content = true;
  seeds = extremum;
}

}  // namespace stfx::ray
