// The procedural scenes behind virtual:NAME. Each is a pure function of
// (size, seed, time): the same seed gives the same frames on every run, and
// frame k does not depend on having drawn frames 0..k-1.
//
// Motion is in units per second of scene time, so a scene looks the same at
// any fps. Everything a scene needs per frame is allocated at construction.
//
// Ownership: make_scene() transfers the scene; render() borrows the image.
#pragma once

#include <cstdint>
#include <memory>

#include "stv/frame.h"

namespace stfx::capture {

enum class VirtualScene {
  Shapes,  // coloured discs and boxes bouncing over a gradient
  Walker,  // a stick figure walking left to right, wrapping, on a still background
  Noise,   // smooth animated value noise
};

class SceneRenderer {
 public:
  virtual ~SceneRenderer() = default;
  // Draws the scene at `seconds` into `out` (RGB, already sized to the scene).
  virtual void render(double seconds, Image& out) = 0;
};

std::unique_ptr<SceneRenderer> make_scene(VirtualScene scene, int width, int height, std::uint64_t seed);

}  // namespace stfx::capture
