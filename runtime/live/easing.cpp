#include "live/easing.h"

#include <cmath>

namespace stfx {

Result<Ease> parse_ease(const std::string& name) {
  if (name == "linear") return Ease::Linear;
  if (name == "in") return Ease::In;
  if (name == "out") return Ease::Out;
  if (name == "in-out") return Ease::InOut;
  if (name == "step") return Ease::Step;
  return bad_input("ease \"" + name + "\" is not one of linear, in, out, in-out, step");
}

Result<Repeat> parse_repeat(const std::string& name) {
  if (name == "hold") return Repeat::Hold;
  if (name == "loop") return Repeat::Loop;
  if (name == "ping-pong") return Repeat::PingPong;
  return bad_input("repeat \"" + name + "\" is not one of hold, loop, ping-pong");
}

double ease(Ease kind, double s) {
  switch (kind) {
    case Ease::Linear:
      return s;
    case Ease::In:
      return s * s;
    case Ease::Out:
      return 1.0 - (1.0 - s) * (1.0 - s);
    case Ease::InOut:
      return s * s * (3.0 - 2.0 * s);
    case Ease::Step:
      return s >= 1.0 ? 1.0 : 0.0;
  }
  return s;
}

Result<Track> Track::create(const EaseTrack& config) {
  if (config.keys.empty()) return bad_input("animate " + config.param + ": no keys");
  Track track;
  track.param_ = config.param;
  for (const auto& key : config.keys) {
    if (!track.keys_.empty() && !(key[0] > track.keys_.back().first)) {
      return bad_input("animate " + config.param + ": key times must increase");
    }
    track.keys_.emplace_back(key[0], key[1]);
  }
  auto e = parse_ease(config.ease);
  if (!e) return e.error();
  auto r = parse_repeat(config.repeat);
  if (!r) return r.error();
  track.ease_ = *e;
  track.repeat_ = *r;
  return track;
}

double Track::at(double seconds) const {
  const double first = keys_.front().first;
  const double last = keys_.back().first;
  double t = seconds;
  const double span = last - first;
  if (t > last && span > 0.0 && repeat_ != Repeat::Hold) {
    const double cycles = std::floor((t - first) / span);
    double local = t - first - cycles * span;
    if (repeat_ == Repeat::PingPong && static_cast<long long>(cycles) % 2 == 1) local = span - local;
    t = first + local;
  }
  if (t <= first) return keys_.front().second;
  if (t >= last) return keys_.back().second;
  std::size_t k = 1;
  while (keys_[k].first < t) ++k;  // few keys: a scan is the fastest
  const auto& [t0, v0] = keys_[k - 1];
  const auto& [t1, v1] = keys_[k];
  return v0 + (v1 - v0) * ease(ease_, (t - t0) / (t1 - t0));
}

}  // namespace stfx
