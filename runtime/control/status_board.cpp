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
  s.upcoming_scene = from_loop.upcoming_scene;
  s.upcoming_in = from_loop.upcoming_in;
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
  s.messages_accepted = from_loop.messages_accepted;
  s.messages_ignored = from_loop.messages_ignored;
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

void StatusBoard::publish_thumbnail(const std::uint8_t* rgb, int width, int height) {
  const std::lock_guard<std::mutex> lock(thumbnail_mutex_);
  thumbnail_.assign(rgb, rgb + static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3);
  thumbnail_width_ = width;
  thumbnail_height_ = height;
}

StatusBoard::Thumbnail StatusBoard::read_thumbnail(std::vector<std::uint8_t>& rgb, int& width, int& height,
                                                   double interval) const {
  const double now = uptime();
  const std::lock_guard<std::mutex> lock(thumbnail_mutex_);
  if (thumbnail_.empty()) return Thumbnail::None;
  if (now - last_thumbnail_read_ < interval) return Thumbnail::TooSoon;
  last_thumbnail_read_ = now;
  rgb = thumbnail_;
  width = thumbnail_width_;
  height = thumbnail_height_;
  return Thumbnail::Ready;
}

StatusSnapshot StatusBoard::read() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return snapshot_;
}

double StatusBoard::uptime() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

}  // namespace stfx
