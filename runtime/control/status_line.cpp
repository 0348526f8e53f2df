#include "control/status_line.h"

#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <ctime>

#include <spdlog/spdlog.h>

namespace stfx {

StatusLine::StatusLine(const Config& config, const RunOptions& options, const FrameSource* source)
    : source_(source),
      path_(config.output.status_file),
      tty_(::isatty(STDERR_FILENO) == 1),
      quiet_(options.quiet),
      to_stderr_(options.status_to_stderr),
      notifier_(options.notifier),
      board_(options.board) {}

StatusLine::~StatusLine() {
  if (!path_.empty() && !last_line_.empty()) write_file("stopped");
  if (drawn_) std::fputc('\n', stderr);
}

void StatusLine::publish_thumbnail(const Frame& output) {
  if (output.format.model != ColourModel::Rgb || output.format.width <= 0) return;
  const int step = (output.format.width + kThumbnailWidth - 1) / kThumbnailWidth;
  const int width = output.format.width / step;
  const int height = output.format.height / step;
  if (width <= 0 || height <= 0) return;
  thumb_.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* row = output.planes[0].row(y * step);
    std::uint8_t* to = thumb_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(width) * 3;
    for (int x = 0; x < width; ++x) {
      const std::uint8_t* from = row + static_cast<std::size_t>(x * step) * 3;
      std::uint8_t* pixel = to + static_cast<std::ptrdiff_t>(x) * 3;
      pixel[0] = from[0];
      pixel[1] = from[1];
      pixel[2] = from[2];
    }
  }
  board_->publish_thumbnail(thumb_.data(), width, height);
}

void StatusLine::tick(const RunStats& stats, const Piece& piece, const FrameReport& report, StatusSnapshot& live,
                      const Frame& output) {
  if (quiet_ && path_.empty() && notifier_ == nullptr && board_ == nullptr) return;
  const auto now = std::chrono::steady_clock::now();
  if (now < next_) return;
  const double wall = std::chrono::duration<double>(now - last_).count();
  const double fps = wall > 0.0 ? static_cast<double>(stats.frames_out - last_frames_) / wall : 0.0;
  char line[256];
  std::snprintf(line, sizeof line, "%.1f s | %.1f fps | dropped %" PRId64 " | buffer %d/%d | scene %s%s%s",
                stats.seconds, fps, stats.dropped, piece.buffer_fill(), piece.buffer_capacity(),
                report.scene != nullptr ? report.scene->c_str() : "-", report.next != nullptr ? " -> " : "",
                report.next != nullptr ? report.next->c_str() : "");
  // -q quiets stderr only: the status file is what a technician reads.
  if (!path_.empty()) {
    last_line_ = line;
    write_file("running");
  } else if (!quiet_ && to_stderr_) {
    if (tty_) {
      // A terminal: one line, updated in place.
      std::fprintf(stderr, "\rstfx: %s\x1b[K", line);
      std::fflush(stderr);
      drawn_ = true;
    } else {
      std::fprintf(stderr, "stfx: %s\n", line);
    }
  }
  if (notifier_ != nullptr) notifier_->status(line);
  live.fps = fps;
  publish(stats, piece, report, live);
  if (board_ != nullptr) publish_thumbnail(output);
  last_ = now;
  last_frames_ = stats.frames_out;
  next_ = now + std::chrono::seconds(1);
}

void StatusLine::publish(const RunStats& stats, const Piece& piece, const FrameReport& report,
                         StatusSnapshot& live) const {
  if (board_ == nullptr) return;
  if (source_ != nullptr) {
    const std::string_view playing = source_->now_playing();
    live.source.assign(playing.data(), playing.size());
  }
  std::uint64_t accepted = 0;
  std::uint64_t ignored = 0;
  const bool counted = presence_ != nullptr && presence_->message_counts(accepted, ignored);
  live.messages_accepted = counted ? static_cast<std::int64_t>(accepted) : -1;
  live.messages_ignored = counted ? static_cast<std::int64_t>(ignored) : -1;
  live.run_seconds = stats.seconds;
  live.frames_in = stats.frames_in;
  live.frames_out = stats.frames_out;
  live.dropped = stats.dropped;
  live.reloads = stats.reloads;
  live.rejected_reloads = stats.rejected_reloads;
  live.buffer_fill = piece.buffer_fill();
  live.buffer_capacity = piece.buffer_capacity();
  if (report.scene != nullptr) live.scene.assign(*report.scene);
  if (report.next != nullptr) {
    live.next_scene.assign(*report.next);
  } else {
    live.next_scene.clear();
  }
  if (report.upcoming != nullptr) {
    live.upcoming_scene.assign(*report.upcoming);
  } else {
    live.upcoming_scene.clear();
  }
  live.upcoming_in = report.upcoming_in;
  live.open = report.open;
  board_->publish(live);
}

void StatusLine::write_file(const char* state) {
  char stamp[64];
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S%z", &local);
  const std::string tmp = path_ + ".tmp";
  bool ok = false;
  if (std::FILE* f = std::fopen(tmp.c_str(), "w")) {
    ok = std::fprintf(f, "%s pid %ld %s | %s\n", stamp, static_cast<long>(::getpid()), state, last_line_.c_str()) > 0;
    ok = std::fclose(f) == 0 && ok;
    ok = ok && std::rename(tmp.c_str(), path_.c_str()) == 0;
    if (!ok) std::remove(tmp.c_str());
  }
  if (!ok && !warned_) {
    spdlog::warn("output.status_file {}: cannot write it ({}); the status line is not recorded", path_,
                 std::strerror(errno));
    warned_ = true;
  }
}

}  // namespace stfx
