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

void StatusBoard::note_error(std::string_view message) {
  const double at = uptime();
  const std::lock_guard<std::mutex> lock(mutex_);
  snapshot_.last_error.assign(message.data(), message.size());
  snapshot_.last_error_uptime = at;
}

StatusSnapshot StatusBoard::read() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return snapshot_;
}

double StatusBoard::uptime() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

}  // namespace stfx
