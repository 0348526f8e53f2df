// Keyframe animation of effect parameters: a track is [time, value] keys with
// an easing between consecutive keys and a repeat rule after the last key.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <array>

#include "core/enum_names.h"
#include "core/result.h"

namespace stfx {

enum class Ease { Linear, In, Out, InOut, Step };
inline constexpr std::array<EnumName<Ease>, 5> kEases{
    {{Ease::Linear, "linear"}, {Ease::In, "in"}, {Ease::Out, "out"}, {Ease::InOut, "in-out"}, {Ease::Step, "step"}}};
enum class Repeat { Hold, Loop, PingPong };
inline constexpr std::array<EnumName<Repeat>, 3> kRepeats{
    {{Repeat::Hold, "hold"}, {Repeat::Loop, "loop"}, {Repeat::PingPong, "ping-pong"}}};

// A parameter animated by keyframes ([[scene.animate]], docs/config.md).
struct EaseTrack {
  std::string param;                        // "front.tilt_x", "gain", "depth", ...
  std::vector<std::array<double, 2>> keys;  // [seconds since the scene started, value], times increasing
  Ease ease = Ease::InOut;
  Repeat repeat = Repeat::Hold;
};

// Eased fraction for s in [0, 1]: in = quadratic ease-in, out = its mirror,
// in-out = smoothstep (C1: no jerk at keys), step = 0 until s reaches 1.
double ease(Ease kind, double s);

class Track {
 public:
  static Result<Track> create(const EaseTrack& config);
  // The value at `seconds` since the scene started.
  [[nodiscard]] double at(double seconds) const;
  [[nodiscard]] const std::string& param() const { return param_; }

 private:
  std::string param_;
  std::vector<std::pair<double, double>> keys_;
  Ease ease_ = Ease::InOut;
  Repeat repeat_ = Repeat::Hold;
};

}  // namespace stfx
