#include "control/live_reload.h"

#include <spdlog/spdlog.h>

#include <utility>
#include <vector>

namespace stfx {
namespace {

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

bool same_status(const StatusConfig& a, const StatusConfig& b) {
  return a.listen == b.listen && a.token == b.token;
}

}  // namespace

LiveReload::LiveReload(const Config& config, const FrameFormat& format, Renderer& renderer, const RunOptions& options,
                       bool synchronous)
    : config_(config),
      options_(options),
      reloader_(config.path, format, renderer, options.memory_budget, synchronous, options.adjust_config,
                options.reload_delay),
      stamp_(options.watch_config ? stamp_of(config.path) : FileStamp{}) {}

void LiveReload::start_if_edited(RunStats& stats, ServiceHeartbeat& heartbeat) {
  if (reloader_.busy()) return;
  const bool forced = options_.reload != nullptr && options_.reload->exchange(false);
  if (!options_.watch_config && !forced) return;
  const FileStamp now = stamp_of(config_.path);
  if (!forced && (now == stamp_ || now == rejected_)) return;
  if (forced) heartbeat.reloading();
  if (now.size == 0) {
    // An editor that saves by truncating, then writing: an empty file is a
    // valid piece (all defaults) but almost surely a save in progress. The
    // content that follows applies as usual.
    spdlog::warn("reload ignored, keeping the running config: {} is empty (a save in progress?)", config_.path);
    rejected_ = now;
    ++stats.rejected_reloads;
    if (forced) heartbeat.reload_done();
    return;
  }
  reloader_.start(now, forced);
}

bool LiveReload::step(Running running, const PresenceFactory& make_presence, RunStats& stats, StatusLine& status,
                      FramePacer& pacer, ServiceHeartbeat& heartbeat) {
  // An edit (or SIGHUP) starts a reload off the frame thread; it is swapped
  // in at the frame boundary after it finished (reloader.h).
  start_if_edited(stats, heartbeat);
  auto done = reloader_.take();
  if (!done) return false;
  if (!done->config) {
    // Each rejected edit is logged once: its stamp is remembered.
    spdlog::warn("reload rejected, keeping the running config: {}", done->config.error().message);
    rejected_ = done->stamp;
    ++stats.rejected_reloads;
  } else {
    swap_in(*done, running, make_presence, stats, status, pacer);
  }
  // A forced reload ends with READY, applied or not (systemd waits for it).
  if (done->forced) heartbeat.reload_done();
  return true;
}

void LiveReload::swap_in(ReloadOutcome& done, Running running, const PresenceFactory& make_presence, RunStats& stats,
                         StatusLine& status, FramePacer& pacer) {
  const Config& reloaded = *done.config;
  if (!same_presence(reloaded.presence, running.piece->config().presence)) {
    running.presence.reset();  // an OSC port must be free before it is bound again
    auto made = make_presence(reloaded);
    if (made) {
      running.presence = std::move(made.value());
    } else {
      spdlog::error("reload: presence: {}; running without presence", made.error().message);
      running.presence = std::make_unique<NoPresence>();
    }
    status.set_presence(running.presence.get());
  }
  done.piece->adopt_buffer(*running.piece);
  running.report = FrameReport{};  // its names pointed into the old piece
  running.piece = std::move(done.piece);
  status.set_path(reloaded.output.status_file);
  pacer.set_prewarm(reloaded.render.prewarm);
  stamp_ = done.stamp;
  ++stats.reloads;
  if (reloaded.source.spec != config_.source.spec) {
    spdlog::warn("reload: the source stays {} until a restart", config_.source.spec);
  }
  if (!same_status(reloaded.status, config_.status)) {
    spdlog::warn("reload: [status] changes take effect at the next start");
  }
  spdlog::info("reloaded {}", config_.path);
  // The fixed config is running: what was wrong before is history.
  if (options_.board != nullptr) options_.board->resolve_errors();
}

}  // namespace stfx
