#include "live/easing.h"

#include <cmath>

namespace stfx {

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
  track.ease_ = config.ease;
  track.repeat_ = config.repeat;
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
