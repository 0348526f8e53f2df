// The run's status line: once a wall-clock second the fps over that second
// and one line, written to stderr or output.status_file (unless quiet),
// handed to the service notifier and published on the status board with a
// thumbnail of the frame shown.
//
// Ownership: the source, presence, notifier and board are borrowed for the run.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "control/config.h"
#include "control/piece.h"
#include "control/run_loop.h"
#include "control/status_board.h"
#include "live/frame_source.h"
#include "live/presence.h"
#include "stv/frame.h"

namespace stfx {

class StatusLine {
 public:
  StatusLine(const Config& config, const RunOptions& options, const FrameSource* source);
  StatusLine(const StatusLine&) = delete;
  StatusLine& operator=(const StatusLine&) = delete;
  // The file says the run stopped (however it ended), so that its numbers are
  // never taken for a live run's.
  ~StatusLine();
  // The presence whose message counts the page shows (borrowed; may change at a reload).
  void set_presence(const PresenceProvider* presence) { presence_ = presence; }
  void set_path(const std::string& path) {
    if (path != path_) warned_ = false;
    path_ = path;
  }

  // Called after every input frame (shown or dropped).
  // `output`: the frame last shown, for the status page's thumbnail.
  void tick(const RunStats& stats, const Piece& piece, const FrameReport& report, StatusSnapshot& live,
            const Frame& output);

  // The numbers to the status board now (at the milestones, and from tick()).
  void publish(const RunStats& stats, const Piece& piece, const FrameReport& report, StatusSnapshot& live) const;

 private:
  // "2026-12-20T16:40:12+0000 pid 4242 running | 12.0 s | 29.9 fps | ...",
  // rewritten whole through a temporary: a reader never sees half a line. A
  // file that cannot be written is said once (per path), then retried quietly.
  void write_file(const char* state);
  // Every k-th pixel of every k-th row, k so that the thumbnail is at most
  // kThumbnailWidth wide, into a buffer sized once.
  void publish_thumbnail(const Frame& output);

  static constexpr int kThumbnailWidth = 320;
  std::vector<std::uint8_t> thumb_;
  const FrameSource* source_;  // borrowed for the run
  const PresenceProvider* presence_ = nullptr;
  std::string path_;
  std::string last_line_;
  bool warned_ = false;
  bool tty_ = false;    // stderr is a terminal
  bool drawn_ = false;  // an in-place line is on the terminal
  bool quiet_ = false;
  bool to_stderr_ = true;
  ServiceNotifier* notifier_ = nullptr;
  StatusBoard* board_ = nullptr;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point next_ = last_ + std::chrono::seconds(1);
  std::int64_t last_frames_ = 0;
};

}  // namespace stfx
