#include "live_source.h"

#include <algorithm>

namespace stfx::capture {

const char* to_string(ReadStatus status) {
  switch (status) {
    case ReadStatus::Frame:
      return "frame";
    case ReadStatus::Timeout:
      return "timeout";
    case ReadStatus::Transient:
      return "transient error";
    case ReadStatus::Gone:
      return "gone";
  }
  return "?";
}

Clock& real_clock() {
  static SteadyClock clock;
  return clock;
}

Result<bool> LiveSource::next(Frame& frame, double& timestamp) {
  const double deadline = now() + kLiveReadTimeout;
  for (;;) {
    std::string why;
    const ReadStatus status = read(frame, timestamp, std::max(0.0, deadline - now()), why);
    if (status == ReadStatus::Frame) return true;
    if (status == ReadStatus::Transient && now() < deadline) continue;
    return internal_error(why);
  }
}

}  // namespace stfx::capture
