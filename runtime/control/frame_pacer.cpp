#include "control/frame_pacer.h"

#include <algorithm>
#include <chrono>

namespace stfx {

FramePacer::FramePacer(FrameSource& source, Clock& clock, const RunOptions& options, double prewarm)
    : source_(source),
      clock_(clock),
      options_(options),
      frame_interval_(1.0 / source.info().fps),
      warmer_(clock.is_virtual() ? 0.0 : prewarm, frame_interval_,
              options.warm != nullptr ? *options.warm : own_counters_) {}

Result<FramePacer::Next> FramePacer::next(int threads, Frame& input, double& t, RunStats& stats) {
  Result<bool> more = false;
  const Next next = warmer_.run(threads, [&]() -> Next {
    double timestamp = 0.0;
    more = source_.next(input, timestamp);
    if (!more || !*more) return Next::End;
    if (first_timestamp_ < 0.0) {
      first_timestamp_ = timestamp;
      if (!clock_.is_virtual()) clock_base_ = clock_.now();
    }
    t = timestamp - first_timestamp_;
    if (options_.max_seconds >= 0.0 && t >= options_.max_seconds) return Next::End;
    ++stats.frames_in;
    const double due = clock_base_ + t;
    if (!clock_.is_virtual() && warmer_.enabled()) {
      const double ahead = due - clock_.now();
      if (ahead > 0.0) {
        warmer_.expect(
            std::chrono::steady_clock::now() +
            std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(ahead)));
      }
    }
    if (clock_.is_virtual() || options_.stop == nullptr) {
      clock_.wait_until(due);
    } else {
      // In slices, so a stop asked for during a long wait (a slow source) is prompt.
      while (!stop_asked() && clock_.now() < due) clock_.wait_until(std::min(due, clock_.now() + 0.05));
      if (stop_asked()) return Next::Stop;
    }
    return Next::Frame;
  });
  if (!more) return more.error();
  return next;
}

bool FramePacer::late(double t) const {
  return !clock_.is_virtual() && clock_.now() > clock_base_ + t + frame_interval_;
}

void FramePacer::set_prewarm(double lead) {
  if (!clock_.is_virtual()) warmer_.set_lead(lead);
}

}  // namespace stfx
