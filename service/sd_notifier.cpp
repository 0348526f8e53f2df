#include "sd_notifier.h"

#include <systemd/sd-daemon.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>

namespace stfx {
namespace {

class SystemdNotifier final : public ServiceNotifier {
 public:
  explicit SystemdNotifier(double watchdog_interval) : watchdog_interval_(watchdog_interval) {}

  void ready() override { send("READY=1"); }
  void watchdog() override { send("WATCHDOG=1"); }
  void status(std::string_view text) override {
    // A fixed buffer: the status goes out once a second without allocating.
    char message[320];
    const int n = std::snprintf(message, sizeof message, "STATUS=%.*s", static_cast<int>(text.size()), text.data());
    if (n > 0) send(message);
  }
  void reloading() override {
    // MONOTONIC_USEC lets systemd >= 253 tie the reload to this moment; older
    // ones ignore the field.
    timespec now{};
    ::clock_gettime(CLOCK_MONOTONIC, &now);
    char message[96];
    std::snprintf(
        message, sizeof message, "RELOADING=1\nMONOTONIC_USEC=%llu",
        static_cast<unsigned long long>(now.tv_sec) * 1000000ULL + static_cast<unsigned long long>(now.tv_nsec / 1000));
    send(message);
  }
  void stopping() override { send("STOPPING=1"); }
  [[nodiscard]] double watchdog_interval() const override { return watchdog_interval_; }

 private:
  static void send(const char* message) {
    // A failure (the socket gone) changes nothing for the piece: the service
    // manager notices on its own.
    (void)sd_notify(0, message);
  }
  double watchdog_interval_ = 0.0;
};

}  // namespace

std::unique_ptr<ServiceNotifier> make_systemd_notifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  if (socket == nullptr || *socket == '\0') return nullptr;
  std::uint64_t usec = 0;
  const double interval = sd_watchdog_enabled(0, &usec) > 0 ? static_cast<double>(usec) / 4e6 : 0.0;
  return std::make_unique<SystemdNotifier>(interval);
}

}  // namespace stfx
