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

#include "control/frame_pacer.h"
#include "control/live_reload.h"
#include "control/piece.h"
#include "control/service_heartbeat.h"
#include "control/status_line.h"
#include "core/fnv_hash.h"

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

// The camera whose buffers the device imports (DMABUF, no CPU copy), or
// nullptr: frames are then copied, as they always can be. Says which, once.
DmabufSource* zero_copy_camera(FrameSource& source, Renderer& renderer) {
  auto* camera = dynamic_cast<DmabufSource*>(&source);
  if (camera == nullptr) return nullptr;
  std::string how;
  if (!renderer.accepts_dmabuf(how)) {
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
  std::uint64_t h = kFnvOffset;
  for (int p = 0; p < frame.format.plane_count(); ++p) h = fnv1a64(frame.planes[static_cast<std::size_t>(p)].pixels, h);
  return h;
}

Result<RunStats> run_piece(const Config& config, FrameSource& source, FrameSink& sink, Clock& clock,
                           const PresenceFactory& make_presence, const RunOptions& options) {
  const FrameFormat& format = source.info().format;
  if (options.renderer == nullptr) return internal_error("run: no renderer (the caller opens one from the table)");
  Renderer& renderer = *options.renderer;
  auto piece = Piece::create(config, format, renderer, options.memory_budget);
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
  live.renderer = renderer.name();
  DmabufSource* const camera = zero_copy_camera(source, renderer);
  FrameReport report;
  const double epoch = local_epoch(config);
  ServiceHeartbeat heartbeat(options.notifier);
  FramePacer pacer(source, clock, options, config.render.prewarm);
  LiveReload reload(config, format, renderer, options, clock.is_virtual());
  double previous = 0.0;
  status.publish(stats, *running, report, live);

  while (options.max_frames < 0 || stats.frames_out < options.max_frames) {
    if (pacer.stop_asked()) break;
    double t = 0.0;
    auto next = pacer.next(running->threads(), input, t, stats);
    if (!next) return next.error();
    if (*next != FramePacer::Next::Frame) break;
    stats.seconds = t;
    if (reload.step({running, visitors, report}, make_presence, stats, status, pacer, heartbeat)) {
      status.publish(stats, *running, report, live);
    }

    const std::int64_t imported_before = running->imported_frames();
    STFX_TRY(running->ingest(input, camera != nullptr ? camera->current_dmabuf() : nullptr));
    stats.imported += running->imported_frames() - imported_before;
    visitors->on_frame(input, t);
    // Real time: more than a frame late, the output frame is dropped (the
    // buffer and the presence still saw the input).
    if (pacer.late(t)) {
      ++stats.dropped;
      status.tick(stats, *running, report, live, output);
      continue;
    }
    visitors->current(t, snapshot);
    const double dt = stats.frames_out == 0 ? pacer.frame_interval() : t - previous;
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
    if (!heartbeat.up()) {
      live.state = "running";
      status.publish(stats, *running, report, live);
    }
    heartbeat.shown(stats.frames_out);
    status.tick(stats, *running, report, live, output);
    if (options.after_frame) options.after_frame(stats.frames_out - 1);
  }
  live.state = "stopping";
  status.publish(stats, *running, report, live);
  heartbeat.stopping();
  STFX_TRY(sink.finish());
  if (options.print_hashes) std::fflush(stdout);
  return stats;
}

}  // namespace stfx
