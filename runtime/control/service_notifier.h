// What the run loop tells a service manager (systemd) about itself. The
// runtime sees only this interface; the sd_notify implementation lives in
// service/ (it needs libsystemd), and NullNotifier is what runs without one.
//
// The loop's side of the protocol (run_loop.cpp):
//  - ready(): once, after the first output frame was handed to the sink
//    (presented); again after each reload asked for by SIGHUP (reloading()
//    before it), which ends the reload for systemd.
//  - watchdog(): only right after a frame was presented, at most every
//    watchdog_interval() seconds. A stalled loop (a source that hangs, a
//    render that never returns, every frame dropped) stops the pings, and the
//    service manager restarts the process.
//  - status(text): once a wall-clock second, the status line (fps, scene).
//  - stopping(): once, when the loop ends.
//
// Calls come from the frame loop's thread; an implementation must not block.
#pragma once

#include <string_view>

namespace stfx {

class ServiceNotifier {
 public:
  virtual ~ServiceNotifier() = default;
  virtual void ready() = 0;
  virtual void watchdog() = 0;
  virtual void status(std::string_view text) = 0;
  virtual void reloading() = 0;
  virtual void stopping() = 0;
  // Seconds between watchdog pings (a fraction of the service manager's
  // timeout); 0: no watchdog, watchdog() is never called.
  [[nodiscard]] virtual double watchdog_interval() const = 0;
};

class NullNotifier final : public ServiceNotifier {
 public:
  void ready() override {}
  void watchdog() override {}
  void status(std::string_view /*text*/) override {}
  void reloading() override {}
  void stopping() override {}
  [[nodiscard]] double watchdog_interval() const override { return 0.0; }
};

}  // namespace stfx
