// Effects on one chosen object (issue 18): what `--object-effect EFFECT`
// means, as a rule saying which frames' object shows in each output frame.
//
//   standstill@T  from frame T on, the object as it was at T stays where it
//                 was; before T the clip plays unchanged
//   reverse       the object's own motion backwards over its frames
//                 [first, last]: output k shows it as at first + last - k
//   speed:K       the object at K times its speed from its first frame:
//                 output k shows it as at first + round((k - first) * K),
//                 nothing once that passes its last frame (K in (0, 64])
//   remove        the object disappears
//   echo:K,D      the object plus K fading copies of it D frames apart, copy
//                 j (as at k - j * D) at opacity (K + 1 - j) / (K + 1)
//   surface:FILE  the object sampled on a surface file's surfaces (one per
//                 output frame), the rest flat
//
// Output frame k is the input frame k with the object's own place there
// filled from the clean plate and the layers below painted over it, oldest
// first (segment/object_compositor.h).
#pragma once

#include <span>
#include <string>

#include "core/result.h"

namespace stfx {

struct ObjectEffect {
  enum class Kind { Standstill, Reverse, Speed, Remove, Echo, Surface };
  Kind kind = Kind::Remove;
  int frame = 0;        // standstill: T
  double speed = 1.0;   // speed: K
  int copies = 0;       // echo: K
  int spacing = 1;      // echo: D
  std::string surface;  // surface: FILE
  std::string text;     // as given, escaped, for messages: "--object-effect 'echo:3,4'"
};

// Parses EFFECT; each problem is one BadInput line quoting it.
Result<ObjectEffect> parse_object_effect(const std::string& text);

// One copy of the object painted into an output frame: the object as it
// was at frame `source`, at its place there, with this opacity.
struct ObjectLayer {
  int source = 0;
  float opacity = 1.0F;
};

// The largest number of layers any effect paints (echo's 1 + K).
inline constexpr int kMaxEchoCopies = 15;
inline constexpr int kMaxObjectLayers = kMaxEchoCopies + 1;

// The object's frames in the clip: [first, last], first = -1 when empty.
struct ObjectSpan {
  int first = -1;
  int last = -1;
  int depth = 0;  // the clip's frames
};

// The layers of output frame k into `out` (kMaxObjectLayers long), oldest
// first; returns how many. Sources outside [first, last] are left out (the
// object is not there). Surface effects have none (they sample, not copy).
int object_layers(const ObjectEffect& effect, const ObjectSpan& span, int k, std::span<ObjectLayer> out);

// True when output frame k is the input frame unchanged (its only layer is
// the object as it is at k, fully opaque, or the object is nowhere near).
bool frame_unchanged(const ObjectEffect& effect, const ObjectSpan& span, int k);

// Checks the effect against the object: standstill's T within the clip and
// a frame where the object is ("the object is not in frame 50: it is in
// frames 10..40"), and that the object is somewhere at all.
Result<void> check_object_effect(const ObjectEffect& effect, const ObjectSpan& span);

}  // namespace stfx
