// The run loop's side of the service manager (control/service_notifier.h):
// READY once the first frame was shown, WATCHDOG while frames are shown (at
// the notifier's interval, the first shown frame included), RELOADING and
// READY around a forced reload, STOPPING exactly once however the loop ends.
//
// Ownership: the notifier is borrowed for the run; nullptr: nothing is sent.
#pragma once

#include <chrono>
#include <cstdint>

#include "control/service_notifier.h"

namespace stfx {

class ServiceHeartbeat {
 public:
  explicit ServiceHeartbeat(ServiceNotifier* notifier);
  ~ServiceHeartbeat() { stopping(); }
  ServiceHeartbeat(const ServiceHeartbeat&) = delete;
  ServiceHeartbeat& operator=(const ServiceHeartbeat&) = delete;

  // A frame was shown (`frames_out` of them so far): READY the first time,
  // then WATCHDOG when due.
  void shown(std::int64_t frames_out);
  // Whether READY was sent (a frame was shown).
  [[nodiscard]] bool up() const { return ready_; }
  // A forced reload (SIGHUP) starts, and ends (applied or not: systemd waits).
  void reloading();
  void reload_done();
  void stopping();

 private:
  ServiceNotifier* notifier_;
  double watchdog_interval_ = 0.0;
  bool ready_ = false;
  std::chrono::steady_clock::time_point last_ping_ = std::chrono::steady_clock::now();
};

}  // namespace stfx
