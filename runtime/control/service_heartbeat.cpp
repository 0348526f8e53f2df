#include "control/service_heartbeat.h"

namespace stfx {

ServiceHeartbeat::ServiceHeartbeat(ServiceNotifier* notifier)
    : notifier_(notifier), watchdog_interval_(notifier != nullptr ? notifier->watchdog_interval() : 0.0) {}

void ServiceHeartbeat::shown(std::int64_t frames_out) {
  if (!ready_) {
    if (notifier_ != nullptr) notifier_->ready();
    ready_ = true;
  }
  if (notifier_ != nullptr && watchdog_interval_ > 0.0) {
    const auto now = std::chrono::steady_clock::now();
    if (frames_out == 1 || std::chrono::duration<double>(now - last_ping_).count() >= watchdog_interval_) {
      notifier_->watchdog();
      last_ping_ = now;
    }
  }
}

void ServiceHeartbeat::reloading() {
  if (notifier_ != nullptr) notifier_->reloading();
}

void ServiceHeartbeat::reload_done() {
  if (notifier_ != nullptr) notifier_->ready();
}

void ServiceHeartbeat::stopping() {
  if (notifier_ != nullptr) notifier_->stopping();
  notifier_ = nullptr;
}

}  // namespace stfx
