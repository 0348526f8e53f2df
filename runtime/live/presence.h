// Presence: where visitors are, as the Liquid-Time effect needs it. Three
// providers feed it (the OpenCV tracker on the incoming frames, OSC/TUIO
// messages, a scripted track from the config); the effect only sees this.
//
// Positions are normalised: x in [0, 1] left to right, y in [0, 1] top to
// bottom of the frame, so a track is independent of the source's size.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "stv/frame.h"

namespace stfx {

struct Visitor {
  float x = 0.5f;
  float y = 0.5f;
  float weight = 1.0f;  // 0..1, how strongly this visitor pushes (blob size, OSC value)
  std::int32_t id = 0;  // stable while the same visitor is followed; 0 = unknown
  // The visitor's box (their blob's), as fractions of the frame's width and
  // height; 0 = unknown (point sources: OSC, a script).
  float width = 0.0f;
  float height = 0.0f;
};

// A fixed-capacity set: no allocation per frame.
struct PresenceSnapshot {
  static constexpr std::size_t kMaxVisitors = 16;
  std::array<Visitor, kMaxVisitors> visitors{};
  std::size_t count = 0;

  void clear() { count = 0; }
  bool add(const Visitor& v) {
    if (count == kMaxVisitors) return false;
    visitors[count++] = v;
    return true;
  }
};

class PresenceProvider {
 public:
  virtual ~PresenceProvider() = default;
  // Called once per input frame, in order, with the frame just pushed (RGB,
  // borrowed for the call) and its time in seconds since the run started.
  virtual void on_frame(const Frame& frame, double seconds) = 0;
  // Visitors at `seconds` (the time of the last on_frame call, normally).
  virtual void current(double seconds, PresenceSnapshot& out) = 0;
  // Presence that listens to messages (OSC): how many it took and ignored
  // since the start, for the status page. False: it takes no messages.
  virtual bool message_counts(std::uint64_t& accepted, std::uint64_t& ignored) const {
    accepted = ignored = 0;
    return false;
  }
};

// Nobody there: the null implementation.
class NoPresence final : public PresenceProvider {
 public:
  void on_frame(const Frame& /*frame*/, double /*seconds*/) override {}
  void current(double /*seconds*/, PresenceSnapshot& out) override { out.clear(); }
};

}  // namespace stfx
