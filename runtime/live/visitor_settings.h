// The visitor effect's settings ([scene.visitors], docs/config.md), declared
// by the effect's module; control/config.h composes them.
#pragma once

#include <array>

#include "core/enum_names.h"

namespace stfx {

// What happens to each tracked visitor (live/visitor_effect.h).
enum class VisitorMode { Freeze, Echo, Remove };
inline constexpr std::array<EnumName<VisitorMode>, 3> kVisitorModes{
    {{VisitorMode::Freeze, "freeze"}, {VisitorMode::Echo, "echo"}, {VisitorMode::Remove, "remove"}}};

struct VisitorEffectConfig {
  VisitorMode mode = VisitorMode::Freeze;  // freeze | echo | remove
  // A visitor's footprint is their blob's box (the tracker gives it); for
  // sources that give only a point (OSC, a script) a box `size` of the frame
  // width wide and `aspect` times as tall.
  double size = 0.15;    // of the frame width, 0..1
  double aspect = 2.0;   // height / width, 0.1..10
  double margin = 0.02;  // the footprint grown on every side, of the frame width, 0..0.5
  // freeze: a statue of the visitor is taken `after` seconds after they are
  // first seen, and again every `every` seconds while they stay (0: once);
  // it stays whole `hold` seconds, then heals.
  double after = 0.5;  // seconds, 0..60
  double every = 0.0;  // seconds, 0..3600
  double hold = 3.0;   // seconds, 0..3600
  // echo: `copies` fading copies of each visitor `spacing` buffer frames
  // apart (copies * spacing <= buffer frames - 1).
  int copies = 3;   // 1..15
  int spacing = 8;  // 1..buffer frames - 1
  // How fast the effect takes a place (remove, echo) and heals once nothing
  // holds it: time constants, as Liquid Time's.
  double attack = 0.1;    // seconds, 0..60
  double relax = 1.5;     // seconds, 0.01..600
  int field_divisor = 4;  // the opacity field runs at 1/divisor of the frame size, 1..64
  // The layer shows only where it differs from the live image: not at all
  // under `key` levels (the largest channel difference), fully from twice
  // that; so a footprint's box of background, or a lighting change since,
  // does not show. 0: the whole footprint.
  int key = 12;  // levels, 0..127
};

}  // namespace stfx
