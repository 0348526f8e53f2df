// The factories that open source specs (source_spec.h: the vocabulary, the
// spec grammar; source_table.h: which folder opens which scheme).
//
// A camera (v4l2:, libcamera:) and anything under faulty: is live; `stfx run`
// opens a live spec through open_supervised_source(), which survives the
// camera stalling or going away (supervisor.h).
//
// Ownership: every factory returns a unique_ptr the caller owns; a wrapper
// (make_fallback_source, the supervisor) takes ownership of the sources given
// to it. A Clock given in SourceOpenOptions must outlive what is opened.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/memory_budget.h"
#include "core/result.h"
#include "live/frame_source.h"
#include "source_spec.h"

namespace stfx {

Result<std::unique_ptr<FrameSource>> open_source(const std::string& spec, const SourceOpenOptions& options = {});

// Plays `primary` until it fails or ends, then `fallback` (opened up front to
// the primary's size by the caller), logging the switch once. Timestamps stay
// strictly increasing across the switch.
std::unique_ptr<FrameSource> make_fallback_source(std::unique_ptr<FrameSource> primary,
                                                  std::unique_ptr<FrameSource> fallback);

// Whether a spec is live (v4l2:, libcamera:, faulty:), i.e. opened under the
// supervisor by open_supervised_source. False for a spec that does not parse.
bool is_live_spec(const std::string& spec);

// The supervisor's timing; the defaults are the behaviour specified for the
// galleries (docs/config.md), tests shorten nothing but the clock.
struct SupervisorTiming {
  double stall = 1.0;           // no frame for this long: show the fallback
  double silent_reopen = 5.0;   // no frame for this long: close the camera and reopen it
  double backoff_min = 1.0;     // first wait before reopening a camera that went away
  double backoff_max = 60.0;    // the wait doubles up to this
  double presence_check = 1.0;  // how often a missing device's node is looked for (a stat)
};

// What `stfx run` opens for [source]: for a file or virtual spec, the source
// (with make_fallback_source when `fallback` is not empty), as before; for a
// live spec, the supervisor: the camera while it delivers, the fallback
// (opened at the camera's size; no fallback: the last frame held) within
// `timing.stall` of it stopping, and the camera again once it is back, with
// reopening backed off from backoff_min to backoff_max and reset when the
// device node reappears. A camera that is absent at start is waited for
// (the frame size then comes from size=, else the fallback's); one that is
// there but cannot do what the spec asks is an error.
Result<std::unique_ptr<FrameSource>> open_supervised_source(const std::string& spec, const std::string& fallback,
                                                            const SourceOpenOptions& options = {},
                                                            const SupervisorTiming& timing = {});

}  // namespace stfx
