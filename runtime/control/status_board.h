// The status of a running piece, shared between the frame loop (which
// publishes it once a wall-clock second and at its milestones) and readers on
// other threads: the technicians' status page (service/status_server.h) and
// the log sink that keeps the last error. A mutex guards a plain snapshot;
// each side holds it only to copy strings, so the frame loop never waits on
// a reader for longer than that copy.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace stfx {

struct StatusSnapshot {
  std::string state = "starting";  // starting (no frame shown yet) | running | stopping
  std::string config;              // the config file
  std::string source;              // the source's description
  std::string renderer = "software";
  std::string scene;           // what is showing; empty before the first frame
  std::string next_scene;      // fading in; empty: none
  std::string upcoming_scene;  // the scene after this one; empty: none
  double upcoming_in = 0.0;    // seconds until it starts fading in
  bool open = true;            // inside the opening hours
  double fps = 0.0;            // output frames per wall second, over the last second
  double run_seconds = 0.0;    // the piece's time (the source's timestamps)
  std::int64_t frames_in = 0;
  std::int64_t frames_out = 0;
  std::int64_t dropped = 0;
  std::int64_t reloads = 0;
  std::int64_t rejected_reloads = 0;
  int buffer_fill = 0;
  int buffer_capacity = 0;
  // Presence that takes messages (OSC): since the start; < 0: none does.
  std::int64_t messages_accepted = -1;
  std::int64_t messages_ignored = -1;
  std::string last_error;           // the last warning or error logged; empty: none so far
  double last_error_uptime = -1.0;  // uptime() when it was logged; < 0: none
  // The errors before it, newest first (at most StatusBoard::kHistory). A
  // reload that applied a fixed config moves the last error here, resolved,
  // so the page no longer shows a problem that is gone.
  struct PastError {
    std::string message;
    double uptime = 0.0;
    bool resolved = false;
  };
  std::vector<PastError> earlier_errors;
};

class StatusBoard {
 public:
  StatusBoard() : start_(std::chrono::steady_clock::now()) {}

  // Everything but the last error, from the frame loop. The board's strings
  // keep their capacity: in steady state a publish allocates nothing.
  void publish(const StatusSnapshot& from_loop);
  void note_error(std::string_view message);
  // A fixed config applied: the last error is history, marked resolved.
  void resolve_errors();
  static constexpr std::size_t kHistory = 5;

  [[nodiscard]] StatusSnapshot read() const;

  // The output, small (RGB, rows packed), from the frame loop once a second:
  // the copy reuses the board's buffer, so a steady size allocates nothing.
  void publish_thumbnail(const std::uint8_t* rgb, int width, int height);
  enum class Thumbnail { Ready, None, TooSoon };
  // A copy of the latest thumbnail, at most one per `interval` wall seconds
  // over every reader together (many clients polling cost no more); None
  // before the first frame, TooSoon within the interval.
  Thumbnail read_thumbnail(std::vector<std::uint8_t>& rgb, int& width, int& height, double interval) const;
  // Wall seconds since the board was made (the process's start, in practice).
  [[nodiscard]] double uptime() const;

 private:
  mutable std::mutex mutex_;
  StatusSnapshot snapshot_;
  mutable std::mutex thumbnail_mutex_;  // a reader's copy never holds up publish()
  std::vector<std::uint8_t> thumbnail_;
  int thumbnail_width_ = 0;
  int thumbnail_height_ = 0;
  mutable double last_thumbnail_read_ = -1e9;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace stfx
