// Presence from OSC: visitors sent by another program (a depth-camera
// tracker, a TUIO tracker such as reacTIVision or a tablet, a show controller)
// as UDP messages, received by a liblo server thread.
//
//   /stfx/visitor  i id, f x, f y [, f weight]   sets or refreshes a visitor
//   /stfx/leave    i id                          removes it
//   /stfx/clear                                  removes everybody
//   /tuio/2Dcur    s "set" i s_id f x f y f X f Y f m   sets a TUIO cursor
//                  s "alive" i s_id ...          removes the cursors not listed
//                  s "fseq" i n                  frame sequence (accepted)
//
// x, y are normalised as in presence.h (TUIO uses the same convention). Any
// other message (unknown path, other type tags or argument counts, x or y
// outside [0, 1] or NaN) is ignored and counted. Visitors not refreshed for
// OscConfig::timeout seconds disappear.
#pragma once

#include <cstdint>
#include <memory>

#include "core/result.h"
#include "live/presence.h"
#include "presence/presence_settings.h"

namespace stfx {

struct OscStats {
  std::uint64_t accepted = 0;
  std::uint64_t ignored = 0;
};

class OscPresence : public PresenceProvider {
 public:
  // Messages since the start.
  [[nodiscard]] virtual OscStats stats() const = 0;
  // The UDP port actually bound (the OS's choice when the config said 0).
  [[nodiscard]] virtual int port() const = 0;
  bool message_counts(std::uint64_t& accepted, std::uint64_t& ignored) const override {
    const OscStats counts = stats();
    accepted = counts.accepted;
    ignored = counts.ignored;
    return true;
  }
};

// Binds config.address:config.port (UDP; port 0 lets the OS choose) and
// starts the receiving thread; destruction stops it. An address that does not
// resolve, or a port in use, is a BadInput error naming the address.
Result<std::unique_ptr<OscPresence>> make_osc_presence(const OscConfig& config);

}  // namespace stfx
