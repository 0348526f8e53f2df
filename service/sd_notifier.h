// systemd's notify protocol (sd_notify(3)) behind control/service_notifier.h:
// READY=1, WATCHDOG=1, STATUS=..., RELOADING=1, STOPPING=1 as datagrams to
// $NOTIFY_SOCKET. Outside systemd (no NOTIFY_SOCKET) there is nothing to tell
// and make_systemd_notifier() returns nullptr.
#pragma once

#include <memory>

#include "control/service_notifier.h"

namespace stfx {

// nullptr when $NOTIFY_SOCKET is not set. The watchdog interval is a quarter
// of $WATCHDOG_USEC (sd_watchdog_enabled(3)), 0 when the watchdog is off.
std::unique_ptr<ServiceNotifier> make_systemd_notifier();

}  // namespace stfx
