#include "control/run_loop.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "control/piece.h"
#include "control/reloader.h"
#include "control/team_warmer.h"

namespace stfx {
namespace {

// Days since 1970-01-01 of a civil date (Howard Hinnant's algorithm).
std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

// Where local time starts: the virtual start of the config, else the wall clock.
double local_epoch(const Config& config) {
  int y = 0;
  int mo = 0;
  int d = 0;
  int h = 0;
  int mi = 0;
  int s = 0;
  if (!config.clock.virtual_start.empty() &&
      std::sscanf(config.clock.virtual_start.c_str(), "%d-%d-%dT%d:%d:%d", &y, &mo, &d, &h, &mi, &s) >= 5) {
    return static_cast<double>(days_from_civil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d))) * 86400.0 +
           h * 3600.0 + mi * 60.0 + s;
  }
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  return static_cast<double>(now) + static_cast<double>(local.tm_gmtoff);
}

LocalTime local_time(double epoch_seconds) {
  const double days = std::floor(epoch_seconds / 86400.0);
  LocalTime t;
  t.seconds = epoch_seconds - days * 86400.0;
  // 1970-01-01 was a Thursday (3 with Monday = 0).
  t.weekday = static_cast<int>(((static_cast<std::int64_t>(days) + 3) % 7 + 7) % 7);
  return t;
}

bool same_presence(const PresenceConfig& a, const PresenceConfig& b) {
  auto same_tracker = [](const TrackerConfig& x, const TrackerConfig& y) {
    return x.scale == y.scale && x.history == y.history && x.threshold == y.threshold && x.min_area == y.min_area &&
           x.max_visitors == y.max_visitors && x.smoothing == y.smoothing;
  };
  auto same_script = [](const std::vector<ScriptedVisitor>& x, const std::vector<ScriptedVisitor>& y) {
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (x[i].weight != y[i].weight || x[i].keys.size() != y[i].keys.size()) return false;
      for (std::size_t k = 0; k < x[i].keys.size(); ++k) {
        const auto& p = x[i].keys[k];
        const auto& q = y[i].keys[k];
        if (p.at != q.at || p.x != q.x || p.y != q.y) return false;
      }
    }
    return true;
  };
  return a.mode == b.mode && same_tracker(a.tracker, b.tracker) && a.osc.port == b.osc.port &&
         a.osc.address == b.osc.address && a.osc.timeout == b.osc.timeout && same_script(a.script, b.script);
}

// Once a wall-clock second: the fps over that second and one status line,
// written to stderr or output.status_file (unless quiet), handed to the
// service notifier and published on the status board.
class StatusLine {
 public:
  StatusLine(const Config& config, const RunOptions& options, const FrameSource* source)
      : source_(source),
        path_(config.output.status_file),
        quiet_(options.quiet),
        to_stderr_(options.status_to_stderr),
        notifier_(options.notifier),
        board_(options.board) {}
  StatusLine(const StatusLine&) = delete;
  StatusLine& operator=(const StatusLine&) = delete;
  // The file says the run stopped (however it ended), so that its numbers are
  // never taken for a live run's.
  ~StatusLine() {
    if (!path_.empty() && !last_line_.empty()) write_file("stopped");
    if (drawn_) std::fputc('\n', stderr);
  }
  // Every k-th pixel of every k-th row, k so that the thumbnail is at most
  // kThumbnailWidth wide, into a buffer sized once.
  void publish_thumbnail(const Frame& output) {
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
        to[3 * x] = from[0];
        to[3 * x + 1] = from[1];
        to[3 * x + 2] = from[2];
      }
    }
    board_->publish_thumbnail(thumb_.data(), width, height);
  }

  // The presence whose message counts the page shows (borrowed; may change at a reload).
  void set_presence(const PresenceProvider* presence) { presence_ = presence; }
  void set_path(const std::string& path) {
    if (path != path_) warned_ = false;
    path_ = path;
  }

  // Called after every input frame (shown or dropped).
  // `output`: the frame last shown, for the status page's thumbnail.
  void tick(const RunStats& stats, const Piece& piece, const FrameReport& report, StatusSnapshot& live,
            const Frame& output) {
    if (quiet_ && path_.empty() && notifier_ == nullptr && board_ == nullptr) return;
    const auto now = std::chrono::steady_clock::now();
    if (now < next_) return;
    const double wall = std::chrono::duration<double>(now - last_).count();
    const double fps = wall > 0.0 ? static_cast<double>(stats.frames_out - last_frames_) / wall : 0.0;
    char line[256];
    std::snprintf(line, sizeof line, "%.1f s | %.1f fps | dropped %" PRId64 " | buffer %d/%d | scene %s%s%s",
                  stats.seconds, fps, stats.dropped, piece.buffer().size(), piece.buffer().capacity(),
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

  // The numbers to the status board now (at the milestones, and from tick()).
  void publish(const RunStats& stats, const Piece& piece, const FrameReport& report, StatusSnapshot& live) const {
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
    live.buffer_fill = piece.buffer().size();
    live.buffer_capacity = piece.buffer().capacity();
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

 private:
  // "2026-12-20T16:40:12+0000 pid 4242 running | 12.0 s | 29.9 fps | ...",
  // rewritten whole through a temporary: a reader never sees half a line. A
  // file that cannot be written is said once (per path), then retried quietly.
  void write_file(const char* state) {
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

  static constexpr int kThumbnailWidth = 320;
  std::vector<std::uint8_t> thumb_;
  const FrameSource* source_;  // borrowed for the run
  const PresenceProvider* presence_ = nullptr;
  std::string path_;
  std::string last_line_;
  bool warned_ = false;
  bool tty_ = ::isatty(STDERR_FILENO) == 1;
  bool drawn_ = false;  // an in-place line is on the terminal
  bool quiet_ = false;
  bool to_stderr_ = true;
  ServiceNotifier* notifier_ = nullptr;
  StatusBoard* board_ = nullptr;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point next_ = last_ + std::chrono::seconds(1);
  std::int64_t last_frames_ = 0;
};

// STOPPING to the notifier exactly once, also when the loop returns an error.
class StoppingGuard {
 public:
  explicit StoppingGuard(ServiceNotifier* notifier) : notifier_(notifier) {}
  ~StoppingGuard() { now(); }
  StoppingGuard(const StoppingGuard&) = delete;
  StoppingGuard& operator=(const StoppingGuard&) = delete;
  void now() {
    if (notifier_ != nullptr) notifier_->stopping();
    notifier_ = nullptr;
  }

 private:
  ServiceNotifier* notifier_ = nullptr;
};

bool same_status(const StatusConfig& a, const StatusConfig& b) {
  return a.listen == b.listen && a.token == b.token;
}

// The camera whose buffers the device imports (DMABUF, no CPU copy), or
// nullptr: frames are then copied, as they always can be. Says which, once.
DmabufSource* zero_copy_camera(FrameSource& source, Renderer* device) {
  auto* camera = dynamic_cast<DmabufSource*>(&source);
  if (device == nullptr || camera == nullptr) return nullptr;
  std::string how;
  if (!device->accepts_dmabuf(how)) {
    spdlog::info("camera frames are copied: {}", how);
    return nullptr;
  }
  std::string why;
  if (camera->enable_dmabuf(why)) {
    spdlog::info("{}", how);
  } else {
    // A camera that is away now exports when it is back (the supervisor
    // remembers): current_dmabuf() tells frame by frame.
    spdlog::info("camera frames are copied for now: {}", why);
  }
  return camera;
}

}  // namespace

std::uint64_t frame_hash(const Frame& frame) {
  std::uint64_t h = 1469598103934665603ULL;
  for (int p = 0; p < frame.format.plane_count(); ++p) {
    for (const std::uint8_t byte : frame.planes[static_cast<std::size_t>(p)].pixels) {
      h ^= byte;
      h *= 1099511628211ULL;
    }
  }
  return h;
}

Result<RunStats> run_piece(const Config& config, FrameSource& source, FrameSink& sink, Clock& clock,
                           const PresenceFactory& make_presence, const RunOptions& options) {
  const FrameFormat& format = source.info().format;
  auto piece = Piece::create(config, format, options.device, options.memory_budget);
  if (!piece) return piece.error();
  std::unique_ptr<Piece> running = std::move(piece.value());
  auto presence = make_presence(config);
  if (!presence) return presence.error();
  std::unique_ptr<PresenceProvider> visitors = std::move(presence.value());

  Frame input;
  input.allocate(format);
  Frame output;
  output.allocate(format);
  PresenceSnapshot snapshot;
  RunStats stats;
  StatusLine status(config, options, &source);
  status.set_presence(visitors.get());
  StatusSnapshot live;  // what the status board is told
  live.config = config.path;
  live.source = source.info().description;
  if (options.device != nullptr) live.renderer = options.device->name();
  DmabufSource* const camera = zero_copy_camera(source, options.device);
  FrameReport report;
  const double epoch = local_epoch(config);
  const double frame_interval = 1.0 / source.info().fps;
  FileStamp stamp = options.watch_config ? stamp_of(config.path) : FileStamp{};
  FileStamp rejected;
  Reloader reloader(config.path, format, options.device, options.memory_budget, clock.is_virtual(),
                    options.adjust_config, options.reload_delay);
  double first_timestamp = -1.0;
  // The real clock's time when the first frame arrived: frames are due
  // relative to it, not to the clock's start, so the piece's set-up (the
  // buffer's allocation, a camera warming up) is not a lateness that a live
  // source could never make up (every frame dropped).
  double clock_base = 0.0;
  double previous = 0.0;
  ServiceNotifier* const notifier = options.notifier;
  StoppingGuard stopping(notifier);
  const double watchdog_interval = notifier != nullptr ? notifier->watchdog_interval() : 0.0;
  bool ready = false;
  auto last_ping = std::chrono::steady_clock::now();
  auto stop_asked = [&options] { return options.stop != nullptr && options.stop->load(); };
  status.publish(stats, *running, report, live);

  // The real clock: the render's threads are kept awake around each frame's
  // expected arrival (render.prewarm). The virtual clock never waits.
  WarmCounters own_counters;
  TeamWarmer warmer(clock.is_virtual() ? 0.0 : config.render.prewarm, frame_interval,
                    options.warm != nullptr ? *options.warm : own_counters);
  enum class Waited { Frame, End, Stop };
  Result<bool> more = false;

  while (options.max_frames < 0 || stats.frames_out < options.max_frames) {
    if (stop_asked()) break;
    double timestamp = 0.0;
    double t = 0.0;
    // The source's next frame, and (real clock) until it is due.
    const Waited waited = warmer.run(running->threads(), [&]() -> Waited {
      more = source.next(input, timestamp);
      if (!more || !*more) return Waited::End;
      if (first_timestamp < 0.0) {
        first_timestamp = timestamp;
        if (!clock.is_virtual()) clock_base = clock.now();
      }
      t = timestamp - first_timestamp;
      if (options.max_seconds >= 0.0 && t >= options.max_seconds) return Waited::End;
      ++stats.frames_in;
      const double due = clock_base + t;
      if (!clock.is_virtual() && warmer.enabled()) {
        const double ahead = due - clock.now();
        if (ahead > 0.0) {
          warmer.expect(
              std::chrono::steady_clock::now() +
              std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(ahead)));
        }
      }
      if (clock.is_virtual() || options.stop == nullptr) {
        clock.wait_until(due);
      } else {
        // In slices, so a stop asked for during a long wait (a slow source) is prompt.
        while (!stop_asked() && clock.now() < due) clock.wait_until(std::min(due, clock.now() + 0.05));
        if (stop_asked()) return Waited::Stop;
      }
      return Waited::Frame;
    });
    if (!more) return more.error();
    if (waited != Waited::Frame) break;
    const double due = clock_base + t;
    stats.seconds = t;

    // An edit (or SIGHUP) starts a reload off the frame thread; it is swapped
    // in at the frame boundary after it finished (reloader.h).
    const bool forced = !reloader.busy() && options.reload != nullptr && options.reload->exchange(false);
    if ((options.watch_config || forced) && !reloader.busy()) {
      const FileStamp now = stamp_of(config.path);
      if (forced || (!(now == stamp) && !(now == rejected))) {
        if (forced && notifier != nullptr) notifier->reloading();
        if (now.size == 0) {
          // An editor that saves by truncating, then writing: an empty file
          // is a valid piece (all defaults) but almost surely a save in
          // progress. The content that follows applies as usual.
          spdlog::warn("reload ignored, keeping the running config: {} is empty (a save in progress?)", config.path);
          rejected = now;
          ++stats.rejected_reloads;
          if (forced && notifier != nullptr) notifier->ready();
        } else {
          reloader.start(now, forced);
        }
      }
    }
    if (auto done = reloader.take()) {
      if (!done->config) {
        // Each rejected edit is logged once: its stamp is remembered.
        spdlog::warn("reload rejected, keeping the running config: {}", done->config.error().message);
        rejected = done->stamp;
        ++stats.rejected_reloads;
      } else {
        const Config& reloaded = *done->config;
        if (!same_presence(reloaded.presence, running->config().presence)) {
          visitors.reset();  // an OSC port must be free before it is bound again
          auto made = make_presence(reloaded);
          if (made) {
            visitors = std::move(made.value());
          } else {
            spdlog::error("reload: presence: {}; running without presence", made.error().message);
            visitors = std::make_unique<NoPresence>();
          }
          status.set_presence(visitors.get());
        }
        done->piece->adopt_buffer(*running);
        report = FrameReport{};  // its names pointed into the old piece
        running = std::move(done->piece);
        status.set_path(reloaded.output.status_file);
        if (!clock.is_virtual()) warmer.set_lead(reloaded.render.prewarm);
        stamp = done->stamp;
        ++stats.reloads;
        if (reloaded.source.spec != config.source.spec) {
          spdlog::warn("reload: the source stays {} until a restart", config.source.spec);
        }
        if (!same_status(reloaded.status, config.status)) {
          spdlog::warn("reload: [status] changes take effect at the next start");
        }
        spdlog::info("reloaded {}", config.path);
        // The fixed config is running: what was wrong before is history.
        if (options.board != nullptr) options.board->resolve_errors();
      }
      // A forced reload ends with READY, applied or not (systemd waits for it).
      if (done->forced && notifier != nullptr) notifier->ready();
      status.publish(stats, *running, report, live);
    }

    const std::int64_t imported_before = running->imported_frames();
    STFX_TRY(running->ingest(input, camera != nullptr ? camera->current_dmabuf() : nullptr));
    stats.imported += running->imported_frames() - imported_before;
    visitors->on_frame(input, t);
    // Real time: more than a frame late, the output frame is dropped (the
    // buffer and the presence still saw the input).
    if (!clock.is_virtual() && clock.now() > due + frame_interval) {
      ++stats.dropped;
      status.tick(stats, *running, report, live, output);
      continue;
    }
    visitors->current(t, snapshot);
    const double dt = stats.frames_out == 0 ? frame_interval : t - previous;
    previous = t;
    // The piece's own time (playlist, animations) from --start on; the wall
    // clock (opening hours) and the run's length are not moved.
    report = running->render(t + options.start_at, dt, local_time(epoch + t), snapshot, output);
    if (report.failure) return *report.failure;
    STFX_TRY(sink.write(output));
    if (options.print_hashes) {
      std::printf("frame %" PRId64 " %016" PRIx64 "\n", stats.frames_out, frame_hash(output));
    }
    ++stats.frames_out;
    // The frame was presented: the service is up (once), and alive.
    if (!ready) {
      live.state = "running";
      status.publish(stats, *running, report, live);
      if (notifier != nullptr) notifier->ready();
      ready = true;
    }
    if (watchdog_interval > 0.0) {
      const auto shown_at = std::chrono::steady_clock::now();
      if (stats.frames_out == 1 || std::chrono::duration<double>(shown_at - last_ping).count() >= watchdog_interval) {
        notifier->watchdog();
        last_ping = shown_at;
      }
    }
    status.tick(stats, *running, report, live, output);
    if (options.after_frame) options.after_frame(stats.frames_out - 1);
  }
  live.state = "stopping";
  status.publish(stats, *running, report, live);
  stopping.now();
  STFX_TRY(sink.finish());
  if (options.print_hashes) std::fflush(stdout);
  return stats;
}

}  // namespace stfx
