// stfx run CONFIG: runs a gallery piece (see runtime/control/run_loop.h), and
// as a systemd service (config/systemd/stfx.service, docs/installation.md):
// sd_notify READY/WATCHDOG/STATUS/RELOADING/STOPPING, logs to the journal
// (rate limited), the status page of [status], SIGHUP reloads the config,
// SIGTERM and SIGINT stop within 2 s.
#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

#include "cli_common.h"
#include "clip_renderers.h"
#include "commands.h"
#include "control/config.h"
#include "control/run_loop.h"
#include "control/status_board.h"
#include "io/format.h"
#include "logging.h"
#include "osc/osc_presence.h"
#include "presence/scripted_presence.h"
#include "presence/tracker.h"
#include "presenters/presenter.h"
#include "sd_notifier.h"
#include "sources.h"
#include "status_server.h"
#include "stop_guard.h"

namespace stfx::cli {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<bool> g_reload{false};

// A stop that the loop has not finished by then (a source blocked in next())
// ends the process at once: SIGTERM never waits for systemd's SIGKILL.
constexpr std::chrono::milliseconds kStopGrace{1700};

extern "C" void on_stop_signal(int /*signal*/) {
  g_stop.store(true);
}

extern "C" void on_reload_signal(int /*signal*/) {
  g_reload.store(true);
}

struct RunArguments {
  std::string config;
  std::string source;
  std::string presence;
  long long frames = -1;
  std::string duration;
  bool virtual_clock = false;
  std::string output;
  bool force = false;
  bool hashes = false;
  bool quiet = false;
  int threads = -1;
  std::string renderer = "software";
  std::string present;  // empty: a window where a display exists and nothing else shows the run
  bool fullscreen = false;
  std::string memory_budget;
  std::string codec;
  int crf = -1;
  std::string scene;  // --scene NAME|INDEX: solo it
  std::string start;  // --start TIME: begin the piece's timeline there
};

// "30", "30s", "2m", "1h", "500ms" -> seconds.
Result<double> parse_duration(const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  const std::string unit = text.substr(used);
  double scale = 0.0;
  if (unit.empty() || unit == "s") scale = 1.0;
  if (unit == "ms") scale = 0.001;
  if (unit == "m" || unit == "min") scale = 60.0;
  if (unit == "h") scale = 3600.0;
  if (used == 0 || scale == 0.0 || !(value >= 0.0)) {
    return bad_input("--duration " + text + ": expected seconds like 30, 30s, 2m, 1h or 500ms");
  }
  return value * scale;
}

class WriterSink final : public FrameSink {
 public:
  explicit WriterSink(std::unique_ptr<FrameWriter> writer) : writer_(std::move(writer)) {}
  Result<void> write(const Frame& frame) override { return writer_->write(frame); }
  Result<void> finish() override { return writer_->finish(); }

 private:
  std::unique_ptr<FrameWriter> writer_;
};

// Shows every output frame and hands it on to the file sink (a tee); a quit
// asked for in the window (Esc, q, close) stops the run like SIGINT does, so
// the file is finished cleanly.
class PresentSink final : public FrameSink {
 public:
  PresentSink(std::unique_ptr<Presenter> presenter, std::unique_ptr<FrameSink> next)
      : presenter_(std::move(presenter)), next_(std::move(next)) {}
  Result<void> write(const Frame& frame) override {
    STFX_TRY(next_->write(frame));
    STFX_TRY(presenter_->present(frame));
    if (presenter_->poll_events(nullptr)) g_stop.store(true);
    return {};
  }
  Result<void> finish() override { return next_->finish(); }

 private:
  std::unique_ptr<Presenter> presenter_;
  std::unique_ptr<FrameSink> next_;
};

Result<std::unique_ptr<PresenceProvider>> make_presence(const Config& config) {
  const PresenceConfig& p = config.presence;
  switch (p.mode) {
    case PresenceMode::Script:
      return make_scripted_presence(p.script);
    case PresenceMode::Tracker:
      return make_tracker_presence(p.tracker);
    case PresenceMode::Osc: {
      auto osc = make_osc_presence(p.osc);
      if (!osc) return osc.error();
      return std::unique_ptr<PresenceProvider>(std::move(osc.value()));
    }
    case PresenceMode::None:
      break;
  }
  return std::unique_ptr<PresenceProvider>(std::make_unique<NoPresence>());
}

Result<std::unique_ptr<FrameSource>> open_sources(const Config& config, const std::string& override_spec) {
  const std::string& spec = override_spec.empty() ? config.source.spec : override_spec;
  // A camera (v4l2:, libcamera:, faulty:) runs under the supervisor: the
  // fallback while it is stalled or away, the camera again when it is back.
  return open_supervised_source(spec, config.source.fallback);
}

// --scene NAME|INDEX: the piece plays that scene alone (its playlist of one).
Result<void> solo_scene(Config& piece, const std::string& chosen) {
  std::size_t index = piece.scenes.size();
  for (std::size_t k = 0; k < piece.scenes.size(); ++k) {
    if (piece.scenes[k].name == chosen) index = k;
  }
  const bool digits = !chosen.empty() &&
                      std::all_of(chosen.begin(), chosen.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
  if (index == piece.scenes.size() && digits && chosen.size() < 9) index = std::stoul(chosen);
  if (index >= piece.scenes.size()) {
    std::string names;
    for (std::size_t k = 0; k < piece.scenes.size() && k < 10; ++k) {
      names += (k > 0 ? ", " : "") + std::to_string(k) + " " + piece.scenes[k].name;
    }
    return bad_input("--scene " + chosen + ": " + piece.path + " has no such scene (expected a name or an index: " +
                     names + (piece.scenes.size() > 10 ? ", ..." : "") + ")");
  }
  SceneConfig scene = piece.scenes[index];
  if (piece.schedule.idle != "black" && piece.schedule.idle != scene.name) piece.schedule.idle = "black";
  piece.scenes = {std::move(scene)};
  return {};
}

int run_command(const RunArguments& args) {
  auto config = load_config(args.config);
  if (!config) return report(config.error());
  if (auto files = check_config_files(*config); !files) return report(files.error());
  // Logging first: under systemd to the journal, rate limited, the last
  // warning or error kept for the status page. -q keeps warnings and errors.
  const bool journal = stderr_is_journal();
  auto board = std::make_shared<StatusBoard>();
  LoggingOptions logging;
  logging.journal = journal;
  logging.board = board;
  logging.level = args.quiet ? spdlog::level::warn : spdlog::level::info;
  install_service_logging(logging);
  // The command line's choices, applied to the config as read and to every
  // reload of it (an edit must not undo --presence, --threads or --scene).
  const auto overrides = [args](Config& piece) -> Result<void> {
    if (args.threads >= 0) piece.render.threads = args.threads;
    if (!args.presence.empty()) {
      const auto mode = enum_from<PresenceMode>(kPresenceModes, args.presence);
      if (!mode) {
        return bad_input("--presence " + args.presence + ": not one of " + names_of<PresenceMode>(kPresenceModes));
      }
      if (*mode == PresenceMode::Script && piece.presence.script.empty()) {
        return bad_input("--presence script: " + piece.path + " has no [[presence.script]] visitors");
      }
      piece.presence.mode = *mode;
    }
    if (!args.scene.empty()) STFX_TRY(solo_scene(piece, args.scene));
    return {};
  };
  if (auto applied = overrides(*config); !applied) return report(applied.error());
  RunOptions options;
  options.adjust_config = overrides;
  if (!args.start.empty()) {
    auto start = parse_duration(args.start);
    if (!start) return report(Error{start.error().kind, "--start: " + start.error().message});
    options.start_at = *start;
  }
  if (!args.memory_budget.empty()) {
    auto budget = MemoryBudget::parse(args.memory_budget);
    if (!budget) return report(Error{budget.error().kind, "--memory-budget: " + budget.error().message});
    options.memory_budget = budget->limit();
  }
  options.max_frames = args.frames;
  options.print_hashes = args.hashes;
  options.quiet = args.quiet;
  // In the journal the status line would be a line a second for months: it
  // goes to systemctl status (STATUS=) and the status page instead.
  options.status_to_stderr = !journal;
  if (!args.duration.empty()) {
    auto seconds = parse_duration(args.duration);
    if (!seconds) return report(seconds.error());
    options.max_seconds = *seconds;
  }
  auto source = open_sources(*config, args.source);
  if (!source) return report(source.error());
  const SourceInfo& info = source.value()->info();

  std::unique_ptr<FrameSink> sink = std::make_unique<NullSink>();
  if (!args.output.empty()) {
    // A replayed file (or its fallback) is never written over, even with --force.
    for (const std::string& spec : {args.source.empty() ? config->source.spec : args.source, config->source.fallback}) {
      if (spec.empty()) continue;
      auto parsed = parse_source_spec(spec);
      if (!parsed || parsed->scheme != "file") continue;
      if (auto same = check_output_is_not_input(parsed->target, args.output); !same) return report(same.error());
    }
    OutputOptions out;
    out.force = args.force;
    out.fps = info.fps;
    if (args.frames > 0) out.frame_count = static_cast<std::size_t>(args.frames);
    out.video_codec = args.codec;
    out.crf = args.crf;
    auto model = output_model_for(args.output, ColourModel::Rgb);
    if (!model) return report(model.error());
    if (*model != ColourModel::Rgb) {
      return report(
          bad_input(args.output + ": stfx run writes RGB outputs (images or video), not " + to_string(*model)));
    }
    auto writer = open_writer(args.output, info.format, out);
    if (!writer) return report(writer.error());
    sink = std::make_unique<WriterSink>(std::move(writer.value()));
  }
  // Neither recorded, hashed nor presented: a newcomer's first run would show
  // nothing. Where a display exists it is shown in a window; elsewhere (a
  // service, ssh) one line says how to see or record it.
  std::string present = args.present;
  if (present.empty()) {
    const bool display = std::getenv("DISPLAY") != nullptr || std::getenv("WAYLAND_DISPLAY") != nullptr;
    const bool observed = !args.output.empty() || args.hashes || !config->status.listen.empty();
    present = (display && !observed && !journal) ? "window" : "offscreen";
    if (present == "offscreen" && !observed) {
      spdlog::info(
          "nothing shows this run: add --present window (on a display), -o out.mp4 (to record it), or "
          "[status] listen (a status page)");
    }
  }
  if (args.fullscreen && present != "window") return report(bad_input("--fullscreen needs --present window"));
  if (present != "offscreen") {
    PresenterOptions shown;
    shown.fullscreen = args.fullscreen;
    shown.hide_cursor = args.fullscreen;  // a gallery screen shows no pointer
    auto presenter = open_presenter(present, shown);
    if (!presenter) return report(presenter.error());
    sink = std::make_unique<PresentSink>(std::move(presenter.value()), std::move(sink));
  }

  // It holds the rolling buffer and samples every effect, whichever it is.
  auto opened = open_logged_renderer(args.renderer);
  if (!opened) return report(opened.error());
  const std::unique_ptr<Renderer> renderer = std::move(opened.value());
  options.renderer = renderer.get();

  // systemd: READY after the first shown frame, WATCHDOG while frames are shown.
  std::unique_ptr<ServiceNotifier> notifier = make_systemd_notifier();
  options.notifier = notifier.get();
  options.board = board.get();
  options.reload = &g_reload;

  std::unique_ptr<StatusServer> status_page;
  if (!config->status.listen.empty()) {
    // config check accepted the address; a port in use is logged and the
    // piece plays on without its page.
    auto address = parse_listen_address(config->status.listen);
    auto server = address ? StatusServer::start(*address, config->status.token, *board)
                          : Result<std::unique_ptr<StatusServer>>(address.error());
    if (server) {
      status_page = std::move(server.value());
      spdlog::info("status page on {}", status_page->url());
    } else {
      spdlog::error("{}; running without the status page", server.error().message);
    }
  }

  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGHUP, on_reload_signal);
  options.stop = &g_stop;
  spdlog::info("running {} on {}", args.config, info.description);
  VirtualClock virtual_clock;
  SteadyClock steady_clock;
  Clock& clock = args.virtual_clock ? static_cast<Clock&>(virtual_clock) : static_cast<Clock&>(steady_clock);
  StopGuard guard(g_stop, kStopGrace, [&notifier] {
    spdlog::error("stop: the run did not end within {} ms (a source blocked?); exiting without finishing the output",
                  kStopGrace.count());
    spdlog::default_logger()->flush();
    if (notifier) notifier->stopping();
    std::_Exit(kExitInternal);
  });
  auto stats = run_piece(*config, *source.value(), *sink, clock, make_presence, options);
  guard.finished();
  if (!stats) return report(stats.error());
  spdlog::info("{} frames in, {} out, {} dropped, {} reloads{}{}", stats->frames_in, stats->frames_out, stats->dropped,
               stats->reloads, args.output.empty() ? "" : ", written to ", args.output);
  return kExitOk;
}

}  // namespace

Command add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArguments>();
  CLI::App* cmd = app.add_subcommand("run", "Run a piece: a config of scenes on a live or replayed source");
  cmd->add_option("config", args->config, "The piece's TOML config (see docs/config.md)")->required();
  cmd->add_option("--source", args->source, "Source spec instead of the config's (file:PATH?loop=1, virtual:NAME)");
  std::vector<std::string> presence_modes;  // the config's own spellings
  presence_modes.reserve(kPresenceModes.size());
  for (const auto& mode : kPresenceModes) presence_modes.emplace_back(mode.name);
  cmd->add_option("--presence", args->presence,
                  "Presence instead of the config's: " + names_of<PresenceMode>(kPresenceModes))
      ->check(CLI::IsMember(presence_modes));
  // A count here, while render and view take a range A:B of input frames:
  // --count is the name; --frames N (hidden) still works, and a range given
  // to it is refused with that said.
  auto* count =
      cmd->add_option("--count", args->frames, "Stop after N output frames")->check(CLI::Range(1LL, 1000000000000LL));
  auto* frames = cmd->add_option("--frames", args->frames)
                     ->check(CLI::Validator(
                         [](std::string& text) -> std::string {
                           if (text.find(':') != std::string::npos) {
                             return "run stops after a count of output frames: --count N (ranges A:B of input "
                                    "frames are for render and view)";
                           }
                           return CLI::Range(1LL, 1000000000000LL)(text);
                         },
                         "N", "count"))
                     ->group("")
                     ->excludes(count);
  cmd->add_option("--duration", args->duration, "Stop after this run time (30s, 2m, 1h)")
      ->excludes(frames)
      ->excludes(count);
  cmd->add_flag("--virtual-clock", args->virtual_clock,
                "Run as fast as possible, each input frame advancing time by 1/fps (bit-identical replays)");
  cmd->add_option("-o,--output", args->output, "Write the output frames (image sequence or video); default: none");
  cmd->add_flag("--force", args->force, "Overwrite an existing output");
  cmd->add_flag("--hash", args->hashes, "Print a hash of every output frame on stdout");
  cmd->add_flag("-q,--quiet", args->quiet, "No status line; only warnings and errors are logged");
  cmd->add_option("--renderer", args->renderer,
                  "software (default) | gles | volumepro[?options] | auto (the first that works here)");
  cmd->add_option("--present", args->present,
                  "window (an SDL2 window; Esc/q quits) | offscreen (none). Default: a window where a display exists "
                  "and neither -o, --hash nor a status page is given")
      ->check(CLI::IsMember({"offscreen", "window"}));
  cmd->add_flag("--fullscreen", args->fullscreen, "With --present window: fullscreen on the desktop, no cursor");
  add_threads_option(*cmd, args->threads, "Render threads (0 = every core; default: the config's)");
  add_video_options(*cmd, args->codec, args->crf);
  cmd->add_option("--scene", args->scene, "Play only this scene (its name or its index from 0), e.g. to rehearse it");
  cmd->add_option("--start", args->start, "Begin the piece's timeline at this time (90s, 2m): jump into the playlist");
  cmd->add_option("--memory-budget", args->memory_budget,
                  "Memory limit for the buffer and the time maps (512M, 8G, 50%; default 75% of RAM)");
  return {cmd, [args] { return run_command(*args); }};
}

}  // namespace stfx::cli
