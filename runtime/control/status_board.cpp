#include "control/status_board.h"

namespace stfx {

void StatusBoard::publish(const StatusSnapshot& from_loop) {
  const std::lock_guard<std::mutex> lock(mutex_);
  StatusSnapshot& s = snapshot_;
  s.state = from_loop.state;
  s.config = from_loop.config;
  s.source = from_loop.source;
  s.renderer = from_loop.renderer;
  s.scene = from_loop.scene;
  s.next_scene = from_loop.next_scene;
  s.open = from_loop.open;
  s.fps = from_loop.fps;
  s.run_seconds = from_loop.run_seconds;
  s.frames_in = from_loop.frames_in;
  s.frames_out = from_loop.frames_out;
  s.dropped = from_loop.dropped;
  s.reloads = from_loop.reloads;
  s.rejected_reloads = from_loop.rejected_reloads;
  s.buffer_fill = from_loop.buffer_fill;
  s.buffer_capacity = from_loop.buffer_capacity;
}

namespace {

void keep(StatusSnapshot& s, bool resolved) {
  if (s.last_error_uptime < 0.0) return;
  s.earlier_errors.insert(s.earlier_errors.begin(), {s.last_error, s.last_error_uptime, resolved});
  if (s.earlier_errors.size() > StatusBoard::kHistory) s.earlier_errors.resize(StatusBoard::kHistory);
}

}  // namespace

void StatusBoard::note_error(std::string_view message) {
  const double at = uptime();
  const std::lock_guard<std::mutex> lock(mutex_);
  keep(snapshot_, false);
  snapshot_.last_error.assign(message.data(), message.size());
  snapshot_.last_error_uptime = at;
}

void StatusBoard::resolve_errors() {
  const std::lock_guard<std::mutex> lock(mutex_);
  keep(snapshot_, true);
  snapshot_.last_error.clear();
  snapshot_.last_error_uptime = -1.0;
}

StatusSnapshot StatusBoard::read() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return snapshot_;
}

double StatusBoard::uptime() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

}  // namespace stfx
