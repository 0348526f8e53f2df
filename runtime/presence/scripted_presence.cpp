#include "presence/scripted_presence.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

namespace stfx {
namespace {

float clamp01(double value) {
  return static_cast<float>(std::clamp(value, 0.0, 1.0));
}

class ScriptedPresence final : public PresenceProvider {
 public:
  explicit ScriptedPresence(std::vector<ScriptedVisitor> visitors) : visitors_(std::move(visitors)) {}

  // The script depends on time alone.
  void on_frame(const Frame& /*frame*/, double /*seconds*/) override {}

  void current(double seconds, PresenceSnapshot& out) override {
    out.clear();
    for (std::size_t i = 0; i < visitors_.size(); ++i) {
      Visitor visitor;
      if (!position_at(visitors_[i], seconds, visitor)) continue;
      visitor.id = static_cast<std::int32_t>(i + 1);
      if (!out.add(visitor)) break;
    }
  }

 private:
  static bool position_at(const ScriptedVisitor& script, double seconds, Visitor& out) {
    const auto& keys = script.keys;
    if (keys.empty() || !(seconds >= keys.front().at) || !(seconds <= keys.back().at)) return false;
    // The first key strictly after `seconds`; the segment runs from the key
    // before it. At the last key's time that is the end, which is present too.
    const auto after = std::upper_bound(keys.begin(), keys.end(), seconds,
                                        [](double t, const ScriptedVisitor::Key& key) { return t < key.at; });
    double x = keys.back().x;
    double y = keys.back().y;
    if (after != keys.end()) {
      const auto& a = *(after - 1);
      const auto& b = *after;
      const double span = b.at - a.at;
      const double f = span > 0.0 ? (seconds - a.at) / span : 0.0;
      x = a.x + (b.x - a.x) * f;
      y = a.y + (b.y - a.y) * f;
    }
    out.x = clamp01(x);
    out.y = clamp01(y);
    out.weight = clamp01(script.weight);
    return true;
  }

  std::vector<ScriptedVisitor> visitors_;
};

}  // namespace

std::unique_ptr<PresenceProvider> make_scripted_presence(std::vector<ScriptedVisitor> visitors) {
  return std::make_unique<ScriptedPresence>(std::move(visitors));
}

}  // namespace stfx
