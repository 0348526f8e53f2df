// The run loop of `stfx run`: frames from a source into the piece's rolling
// buffer, presence updated, one output frame rendered per input frame and
// handed to a sink, paced by a clock; the config file watched for edits.
//
//  - Pacing: with the real clock an input frame is waited for until its
//    timestamp; when rendering falls more than a frame behind, output frames
//    are dropped (the buffer still takes every input frame). The virtual
//    clock never waits and advances 1/fps per frame: a replay is bit-identical.
//  - Hot reload: the file is checked at every frame boundary (one stat()); a
//    valid new config replaces the piece before the next frame, keeping the
//    source and (when its shape is unchanged) the rolling buffer; an invalid
//    one is logged once and the running piece kept. RunOptions::reload (set
//    by SIGHUP) forces a reload at the next frame boundary even when the file
//    looks unchanged.
//  - Status: once a wall-clock second, one line (fps, dropped, buffer fill,
//    scene) on stderr or into output.status_file, the same line to the
//    service notifier (systemd's STATUS=) and the numbers to the status board.
//  - Service: the notifier hears READY after the first presented frame,
//    WATCHDOG only right after presented frames, RELOADING/READY around a
//    forced reload and STOPPING at the end (control/service_notifier.h).
//  - Stopping: RunOptions::stop is looked at before each frame and while the
//    real clock waits for one (in slices of 50 ms), so a stop is prompt.
//  - Pre-warm: with the real clock and more than one render thread, the wait
//    for each frame (the source's next() and the pacing) runs as thread 0 of
//    an OpenMP region whose other threads sleep until render.prewarm before
//    the frame is expected, then spin until it came (or as long again after),
//    so the render finds them awake (control/team_warmer.h). Frames and
//    output are the same with it or without.
//  - Messages (rejected reloads, ...) go to spdlog's default logger.
//
// Ownership: every reference is borrowed for the call; the piece and the
// presence provider are owned by the loop.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>

#include "control/config.h"
#include "control/service_notifier.h"
#include "control/status_board.h"
#include "control/team_warmer.h"
#include "core/result.h"
#include "live/clock.h"
#include "live/frame_source.h"
#include "live/presence.h"
#include "render/renderer.h"
#include "stv/frame.h"

namespace stfx {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual Result<void> write(const Frame& frame) = 0;  // borrowed for the call
  virtual Result<void> finish() = 0;
};

class NullSink final : public FrameSink {
 public:
  Result<void> write(const Frame& /*frame*/) override { return {}; }
  Result<void> finish() override { return {}; }
};

// Makes the presence provider a config asks for (the app links the tracker
// and OSC implementations; tests pass their own).
using PresenceFactory = std::function<Result<std::unique_ptr<PresenceProvider>>(const Config&)>;

struct RunOptions {
  std::int64_t max_frames = -1;             // stop after this many output frames (< 0: no limit)
  double max_seconds = -1.0;                // stop after this much run time (< 0: no limit)
  bool print_hashes = false;                // "frame N HASH" per output frame on stdout (FNV-1a 64 of the pixels)
  bool watch_config = true;                 // hot reload from Config::path
  bool quiet = false;                       // no status line
  bool status_to_stderr = true;             // false: the status line only into output.status_file (under journald)
  const std::atomic<bool>* stop = nullptr;  // set by a signal handler: finish cleanly
  // Set by SIGHUP: reload the config at the next frame boundary even if the
  // file did not change; the loop clears it.
  std::atomic<bool>* reload = nullptr;
  // systemd's side (READY, WATCHDOG, STATUS, RELOADING, STOPPING), borrowed;
  // nullptr: none.
  ServiceNotifier* notifier = nullptr;
  // Where the status page reads the run's numbers, borrowed; nullptr: none.
  StatusBoard* board = nullptr;
  // The renderer that holds the rolling buffer and samples every effect
  // (software, GLES, VolumePro: the caller opens it from the table),
  // borrowed for the run. Required.
  Renderer* renderer = nullptr;
  // Bytes the piece's buffer and maps may take (0: 75 % of physical RAM).
  std::uint64_t memory_budget = 0;
  // Tests: seconds a reload's worker waits before reading the file (a slow
  // reload, to check that frames keep flowing meanwhile).
  double reload_delay = 0.0;
  // Applied to every reloaded config before it is checked further (the
  // command line's overrides); an error rejects the reload. Null: none.
  std::function<Result<void>(Config&)> adjust_config;
  // Seconds of the piece's own time at the first frame (run --start): the
  // playlist and animations begin there; the wall clock (opening hours) and
  // the run's length (max_seconds) are not moved.
  double start_at = 0.0;
  // Called after every output frame with its index (tests edit the config here).
  std::function<void(std::int64_t)> after_frame;
  // The pre-warm's counters (control/team_warmer.h), borrowed; nullptr: none.
  WarmCounters* warm = nullptr;
};

struct RunStats {
  std::int64_t frames_in = 0;
  std::int64_t frames_out = 0;
  std::int64_t dropped = 0;
  std::int64_t reloads = 0;           // configs applied after the first
  std::int64_t rejected_reloads = 0;  // invalid edits kept out
  std::int64_t imported = 0;          // input frames the device took as DMABUF (no CPU copy)
  double seconds = 0.0;               // run time reached
};

Result<RunStats> run_piece(const Config& config, FrameSource& source, FrameSink& sink, Clock& clock,
                           const PresenceFactory& make_presence, const RunOptions& options);

// FNV-1a 64 of a frame's pixels: the golden hashes of the replay tests.
std::uint64_t frame_hash(const Frame& frame);

}  // namespace stfx
