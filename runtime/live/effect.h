// An effect turns the rolling STV into one output frame: each is a kind of
// sampling surface (planes, a per-pixel time map, the Liquid-Time field) that
// the renderer evaluates, whichever it is (software, GLES, VolumePro): effects
// only ever call the Renderer interface. Effects are made when a config is
// loaded and then allocate nothing per frame.
//
// Ownership: the controller owns its effects (unique_ptr); the context's
// references are borrowed for the call.
#pragma once

#include <cstdint>
#include <string>

#include "live/presence.h"
#include "render/renderer.h"
#include "stv/frame.h"

namespace stfx {

struct RenderContext {
  // Holds the rolling buffer (capacity frames once filled, see
  // live/frame_intake.h) and samples it.
  Renderer& renderer;
  double scene_time = 0.0;  // seconds since the scene started
  double dt = 0.0;          // seconds since the previous output frame
  const PresenceSnapshot& presence;
  int threads = 1;
};

class Effect {
 public:
  virtual ~Effect() = default;
  // `out` is allocated to the buffer's format by the caller. Fails only when
  // the renderer fails.
  virtual Result<void> render(const RenderContext& ctx, Frame& out) = 0;
  // The scene (re)starts: forget any state (the Liquid-Time field).
  virtual void reset() {}
  // Where an animatable parameter lives (bound once, written per frame by the
  // animation); nullptr when the effect has no such parameter.
  virtual double* param(const std::string& /*name*/) { return nullptr; }
};

// The newest frame, unchanged.
class PassthroughEffect final : public Effect {
 public:
  Result<void> render(const RenderContext& ctx, Frame& out) override;
};

// out = a * (1 - weight) + b * weight, integer and exact at weight 0 and 1.
void crossfade(const Frame& a, const Frame& b, double weight, Frame& out, int threads);

// Fills a frame with one colour.
void fill(Frame& out, std::uint8_t r, std::uint8_t g, std::uint8_t b);

}  // namespace stfx
