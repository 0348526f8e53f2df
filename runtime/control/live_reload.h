// Hot reload at the frame boundary, the run loop's part of it: notices an
// edit of the config file (or SIGHUP), starts the Reloader (reloader.h: read,
// check and build off the frame thread), and swaps a finished piece in with
// what depends on it: the presence when its settings changed, the status
// file, the prewarm. A rejected edit (or an empty file, a save in progress)
// is logged once and the running piece plays on.
//
// Ownership: the running piece and presence stay the caller's (unique_ptrs
// swapped in place); everything else is borrowed for the run.
#pragma once

#include <memory>

#include "control/frame_pacer.h"
#include "control/piece.h"
#include "control/reloader.h"
#include "control/run_loop.h"
#include "control/service_heartbeat.h"
#include "control/status_line.h"

namespace stfx {

class LiveReload {
 public:
  LiveReload(const Config& config, const FrameFormat& format, Renderer& renderer, const RunOptions& options,
             bool synchronous);

  // The running pieces' view of the world, borrowed for one step.
  struct Running {
    std::unique_ptr<Piece>& piece;
    std::unique_ptr<PresenceProvider>& presence;
    FrameReport& report;
  };

  // Once per input frame. True when the running piece changed or an edit
  // was rejected (the caller publishes the status).
  bool step(Running running, const PresenceFactory& make_presence, RunStats& stats, StatusLine& status,
            FramePacer& pacer, ServiceHeartbeat& heartbeat);

 private:
  void start_if_edited(RunStats& stats, ServiceHeartbeat& heartbeat);
  void swap_in(ReloadOutcome& done, Running running, const PresenceFactory& make_presence, RunStats& stats,
               StatusLine& status, FramePacer& pacer);

  const Config& config_;  // the config the run started with (its path, source and status)
  const RunOptions& options_;
  Reloader reloader_;
  FileStamp stamp_;     // of the config running
  FileStamp rejected_;  // of the last edit refused
};

}  // namespace stfx
