// Liquid Time (after Camille Utterback's installation): a per-pixel delay
// field that a visitor's presence pushes deeper into the past where they
// stand, and that heals back like a pond once they leave.
//
// The field D runs at 1/field_divisor of the frame size (it is smooth; the
// render upsamples it bilinearly per pixel). Per output frame of dt seconds,
// for every cell:
//   P      = max over visitors of weight * falloff(distance / radius)
//   target = depth * P
//   D     += (target - D) * (1 - exp(-dt / tau)),  tau = attack while sinking
//            (target > D), relax while healing
// so a visitor standing still takes the image under them to `depth` frames,
// and after they leave the delay decays as exp(-t / relax). Optional:
// diffusion (the delay spreads to neighbouring cells) and ripple (a damped
// wave on the surface, excited by the field's changes: rings on a pond that
// die away, so the standing depth is still reached). Far from every visitor D stays exactly
// 0 and the output is the input frame, bit for bit.
#pragma once

#include <memory>
#include <vector>

#include "core/result.h"
#include "live/cell_field.h"
#include "live/effect.h"
#include "live/liquid_settings.h"

namespace stfx {

class LiquidTimeEffect final : public Effect {
 public:
  static Result<std::unique_ptr<LiquidTimeEffect>> create(const LiquidConfig& config, int width, int height,
                                                          int capacity);
  Result<void> render(const RenderContext& ctx, Frame& out) override;
  void reset() override;
  double* param(const std::string& name) override;

  // The field's delay (frames) at a normalised position, bilinear: for tests
  // and the status page.
  [[nodiscard]] double delay_at(double x, double y) const;
  // Advances the field by dt seconds with this presence (render() calls it).
  void step(const PresenceSnapshot& presence, double dt);

 private:
  [[nodiscard]] double presence_at(const PresenceSnapshot& presence, double x, double y) const;
  void spread(double dt, const std::vector<float>& before);

  int width_ = 0;
  int height_ = 0;
  int field_w_ = 0;
  int field_h_ = 0;
  int divisor_ = 8;
  int capacity_ = 0;
  double depth_ = 60.0;
  double radius_ = 0.15;
  double attack_ = 0.3;
  double relax_ = 2.0;
  double diffusion_ = 0.0;
  double ripple_ = 0.0;
  Falloff falloff_ = Falloff::Smooth;
  int shutter_ = 1;
  std::vector<float> field_;     // field_w x field_h
  std::vector<float> velocity_;  // ripple: the surface's velocity
  std::vector<float> surface_;   // ripple: the surface's height, shown on top of the field
  std::vector<float> before_;    // the field before this step (what excites the ripple)
  std::vector<float> shown_;     // field + ripple, clamped: what render() and delay_at() read
  std::vector<float> scratch_;   // diffusion pass
  CellColumns columns_;          // per output column: its bilinear pair of cells
  std::vector<float> delays_;    // width x height: the frame's per-pixel delays, what the renderer samples
  int max_threads_ = 1;
};

}  // namespace stfx
