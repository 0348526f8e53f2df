// The run loop's pacer: the source's next frame and, under the real clock,
// the wait until it is due, with the render's threads kept awake around its
// arrival (render.prewarm, control/team_warmer.h). Frames are due relative
// to the real clock's time when the first one arrived, so the piece's set-up
// (the buffer's allocation, a camera warming up) is not a lateness that a
// live source could never make up. The virtual clock never waits.
//
// Ownership: the source, the clock and the options are borrowed for the run.
#pragma once

#include <cstdint>

#include "control/run_loop.h"
#include "control/team_warmer.h"
#include "core/result.h"
#include "live/clock.h"
#include "live/frame_source.h"
#include "stv/frame.h"

namespace stfx {

class FramePacer {
 public:
  enum class Next { Frame, End, Stop };

  FramePacer(FrameSource& source, Clock& clock, const RunOptions& options, double prewarm);
  FramePacer(const FramePacer&) = delete;
  FramePacer& operator=(const FramePacer&) = delete;

  // Reads the next frame into `input` and waits until it is due; `t` is its
  // run time (seconds since the first frame). End: the source ended, or the
  // run's max_seconds was reached; Stop: options.stop was set while waiting.
  // `threads`: the render's team, kept awake. Counts stats.frames_in.
  Result<Next> next(int threads, Frame& input, double& t, RunStats& stats);

  // Real clock only: whether it is more than a frame interval past t's due
  // time (the output frame is then dropped).
  [[nodiscard]] bool late(double t) const;
  [[nodiscard]] bool stop_asked() const { return options_.stop != nullptr && options_.stop->load(); }
  [[nodiscard]] double frame_interval() const { return frame_interval_; }
  // A reload changed render.prewarm.
  void set_prewarm(double lead);

 private:
  FrameSource& source_;
  Clock& clock_;
  const RunOptions& options_;
  double frame_interval_;
  double first_timestamp_ = -1.0;
  double clock_base_ = 0.0;
  WarmCounters own_counters_;
  TeamWarmer warmer_;
};

}  // namespace stfx
