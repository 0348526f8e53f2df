// Liquid Time's settings ([scene.liquid], docs/config.md), declared by the
// effect's module; control/config.h composes them.
#pragma once

#include <array>
#include <cmath>

#include "core/enum_names.h"

namespace stfx {

// How a visitor's presence falls off with distance (live/liquid_time.h).
enum class Falloff { Smooth, Linear, Gaussian };
inline constexpr std::array<EnumName<Falloff>, 3> kFalloffs{
    {{Falloff::Smooth, "smooth"}, {Falloff::Linear, "linear"}, {Falloff::Gaussian, "gaussian"}}};

// A visitor's influence at r = distance / radius (1 at the visitor): smooth
// (1 - r^2)^2, linear 1 - r, gaussian exp(-2 r^2) (sigma = radius / 2, cut
// where it falls under 2 %); 0 beyond.
inline double falloff_weight(Falloff falloff, double r) {
  switch (falloff) {
    case Falloff::Smooth:
      return r < 1.0 ? (1.0 - r * r) * (1.0 - r * r) : 0.0;
    case Falloff::Linear:
      return r < 1.0 ? 1.0 - r : 0.0;
    case Falloff::Gaussian:
      return r < 1.4 ? std::exp(-2.0 * r * r) : 0.0;
  }
  return 0.0;
}

struct LiquidConfig {
  double depth = 60.0;                // frames a visitor pushes the image into the past, 0..buffer-1
  double radius = 0.15;               // of the frame width, 0..1
  Falloff falloff = Falloff::Smooth;  // smooth | linear | gaussian
  double attack = 0.3;                // time constant of sinking under a visitor, seconds, 0..60
  double relax = 2.0;                 // time constant of healing once the visitor left, seconds, 0.01..600
  double diffusion = 0.0;             // spreading of the delay field per second, 0..1
  double ripple = 0.0;                // strength of pond-like waves, 0..1
  int field_divisor = 8;              // the delay field runs at 1/divisor of the frame size, 1..64
  int shutter = 1;                    // as the time map's
};

}  // namespace stfx
