// The supervisor: a live source that survives its camera. It plays the
// camera while frames come; within `stall` (1 s) of them stopping it plays
// the fallback (or holds the last frame when there is none), so the output
// never stops for longer than that; when the camera is gone (ENODEV, or
// silent for `silent_reopen`) it closes it and reopens it, waiting 1 s, 2 s,
// 4 s ... up to 60 s between tries, and trying at once when the device node
// reappears (a stat once a second), so a camera that comes back is used again
// within about a second, without a restart. Each transition is logged once.
//
// It does all of this inside next(), on the caller's thread: the camera's
// reads are bounded by their deadline, the tries are a few ioctls, and in
// between nothing runs, so an outage costs no CPU beyond the fallback's own.
// Time comes from the given clock: a VirtualClock runs a thousand outages in
// seconds with the real constants.
//
// Ownership: the supervisor owns the opener, the camera it opened, the
// fallback and (when it was given none) its clock.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "live/clock.h"
#include "live_source.h"
#include "sources.h"

namespace stfx::capture {

class Supervisor : public FrameSource, public DmabufSource {
 public:
  enum class State {
    Live,     // the camera's frames
    Waiting,  // the camera is open but silent: the fallback's frames
    Closed,   // the camera is closed (gone): the fallback's frames, reopening with backoff
  };

  struct Stats {
    std::uint64_t live_frames = 0;
    std::uint64_t fallback_frames = 0;  // fallback or held frames
    std::uint64_t stalls = 0;           // Live -> Waiting
    std::uint64_t losses = 0;           // -> Closed
    std::uint64_t returns = 0;          // -> Live again
    std::uint64_t open_attempts = 0;    // reopenings tried
    std::uint64_t presence_checks = 0;
    double longest_away = 0;  // seconds from leaving Live to coming back
  };

  [[nodiscard]] virtual State state() const = 0;
  [[nodiscard]] virtual const Stats& stats() const = 0;
  [[nodiscard]] virtual const LiveOpener& opener() const = 0;
};

const char* to_string(Supervisor::State state);

// `primary`: the camera as opened at start, or nullptr when it was absent
// (then the first try comes after backoff_min). `fallback`: nullptr to hold
// the last frame; otherwise of `format`. `clock`: nullptr for a steady clock
// of the supervisor's own (then `reopen` must not name another).
// `reopen.size` is set to `format` for every reopening.
std::unique_ptr<Supervisor> make_supervisor(std::unique_ptr<LiveOpener> opener, std::unique_ptr<LiveSource> primary,
                                            std::unique_ptr<FrameSource> fallback, const FrameFormat& format,
                                            double fps, std::shared_ptr<Clock> clock, SourceOpenOptions reopen,
                                            const SupervisorTiming& timing);

}  // namespace stfx::capture
