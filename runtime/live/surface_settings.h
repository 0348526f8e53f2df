// The surface effect's settings ([scene.surface], docs/config.md), declared
// by the effect's module; control/config.h composes them.
#pragma once

#include <array>
#include <string>

#include "live/liquid_settings.h"
#include "live/plane_settings.h"

namespace stfx {

struct SurfaceEffectConfig {
  // A surface file (docs/formats.md) whose third coordinate is the age in
  // frames (0 = the newest) instead of t; x, y are the frame's voxels.
  std::string file;
  std::string file_place;  // "FILE:LINE:COLUMN: scene[K].surface.file", for a later check
  // The frame size the file's x, y are written for; 0: the buffer's. Its
  // surfaces are scaled to the buffer's frame.
  std::array<int, 2> size{0, 0};
  PlaneCycle cycle = PlaneCycle::Loop;  // through the file's frames: loop | ping-pong
  // Visitors push the control points near them (bezier and nurbs surfaces)
  // `depth` frames deeper into the past and they heal back, as Liquid Time's
  // field does (the Khronos Projector's elastic screen).
  bool presence = false;
  double depth = 30.0;                // frames, 0..buffer-1
  double radius = 0.15;               // of the frame width, 0..1
  Falloff falloff = Falloff::Smooth;  // smooth | linear | gaussian
  double attack = 0.3;                // seconds, 0..60
  double relax = 2.0;                 // seconds, 0.01..600
};

}  // namespace stfx
