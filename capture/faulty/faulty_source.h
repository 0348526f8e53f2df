// faulty:INNER — a fault-injecting wrapper around any source, for tests and
// for technicians rehearsing failures before an opening:
//
//   drop=P          drop each frame with probability P (0..1): drop=1 is a stalled camera
//   delay-ms=D      hold each frame D ms (0..60000) before delivering it; past the
//                   read's deadline (1 s) the frame is lost and the read times out
//   error-every=K   every K-th frame fails (a V4L2 inner: the buffer comes back
//                   with V4L2_BUF_FLAG_ERROR; another inner: the read fails once)
//   unplug-at=F     the device goes away after F frames (counted since it was
//                   last plugged in): a V4L2 inner then gets ENODEV on every call
//                   and its node vanishes, through the real source's error paths
//   replug-after=S  and comes back S seconds later (default: never)
//   cycles=N        unplug N times (default 1; 0: for ever)
//   fault-seed=N    the drop sequence (default 1): the same seed, the same drops
//
// The wrapper's own keys are taken out of the query wherever they stand; the
// rest stay with the inner spec: faulty:v4l2:/dev/video0?size=640x480&unplug-at=300
// is v4l2:/dev/video0?size=640x480 unplugged after 300 frames. A file or
// virtual inner is delivered at its own rate in real time, like a camera.
//
// Ownership: the wrapper's state (the unplug schedule, the counters) is shared
// by the opener and every source it opens, so the schedule carries on across
// the supervisor's reopenings.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "core/result.h"
#include "live/clock.h"
#include "live_source.h"
#include "source_spec.h"
#include "v4l2/v4l2_device.h"

namespace stfx::capture {

struct FaultPlan {
  double drop = 0;
  double delay_ms = 0;
  std::uint64_t error_every = 0;  // 0: never
  std::uint64_t unplug_at = 0;    // 0: never
  double replug_after = -1;       // < 0: never
  std::uint64_t cycles = 1;       // 0: for ever
  std::uint64_t seed = 1;
};

// The keys faulty: takes (split from the inner spec's by the parser).
bool is_fault_key(const std::string& key);

// Checks the wrapper's parameters (the inner spec is checked by the parser).
Result<FaultPlan> fault_plan(const SourceSpec& spec);

// What the wrapper has done so far, for tests and the log.
struct FaultCounters {
  std::uint64_t frames = 0;  // delivered
  std::uint64_t dropped = 0;
  std::uint64_t errors = 0;
  std::uint64_t unplugs = 0;
  std::uint64_t replugs = 0;
};

// The opener the supervisor uses for a faulty: spec (`clock`: the time base
// of delays and replug times; it must outlive the opener and its sources).
// A v4l2: inner is opened through a fault-injecting device layer over the
// current one (v4l2::current_device_layer()).
Result<std::unique_ptr<LiveOpener>> make_faulty_opener(const SourceSpec& spec, Clock& clock);

// open_source() for faulty: (one opening; a source that went away stays gone).
Result<std::unique_ptr<FrameSource>> open_faulty_source(const SourceSpec& spec, const SourceOpenOptions& options);

// The counters of a faulty opener (nullptr for another opener).
const FaultCounters* fault_counters(const LiveOpener& opener);

}  // namespace stfx::capture
