// Keyframe animation of effect parameters: a track is [time, value] keys with
// an easing between consecutive keys and a repeat rule after the last key.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "control/config.h"
#include "core/result.h"

namespace stfx {

enum class Ease { Linear, In, Out, InOut, Step };
enum class Repeat { Hold, Loop, PingPong };

Result<Ease> parse_ease(const std::string& name);
Result<Repeat> parse_repeat(const std::string& name);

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
