// stfx run CONFIG: runs a gallery piece (see runtime/control/run_loop.h).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "control/config.h"
#include "control/run_loop.h"
#include "io/format.h"
#include "osc/osc_presence.h"
#include "presence/scripted_presence.h"
#include "presence/tracker.h"
#include "presenters/presenter.h"
#include "renderer.h"
#include "sources.h"

namespace stfx::cli {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_stop_signal(int /*signal*/) {
  g_stop.store(true);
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
  std::string present = "offscreen";
  bool fullscreen = false;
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
  if (p.mode == "script") return make_scripted_presence(p.script);
  if (p.mode == "tracker") return make_tracker_presence(p.tracker);
  if (p.mode == "osc") {
    auto osc = make_osc_presence(p.osc);
    if (!osc) return osc.error();
    return std::unique_ptr<PresenceProvider>(std::move(osc.value()));
  }
  return std::unique_ptr<PresenceProvider>(std::make_unique<NoPresence>());
}

Result<std::unique_ptr<FrameSource>> open_sources(const Config& config, const std::string& override_spec) {
  const std::string& spec = override_spec.empty() ? config.source.spec : override_spec;
  auto primary = open_source(spec);
  if (!primary) return primary.error();
  if (config.source.fallback.empty()) return std::move(primary.value());
  const FrameFormat& format = primary.value()->info().format;
  auto fallback = open_source(config.source.fallback, {std::make_pair(format.width, format.height)});
  if (!fallback) return fallback.error();
  return make_fallback_source(std::move(primary.value()), std::move(fallback.value()));
}

int run_command(const RunArguments& args) {
  auto config = load_config(args.config);
  if (!config) return report(config.error());
  if (args.threads >= 0) config->render.threads = args.threads;
  if (!args.presence.empty()) {
    if (args.presence == "script" && config->presence.script.empty()) {
      return report(bad_input("--presence script: " + args.config + " has no [[presence.script]] visitors"));
    }
    config->presence.mode = args.presence;
  }
  RunOptions options;
  options.max_frames = args.frames;
  options.print_hashes = args.hashes;
  options.quiet = args.quiet;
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
    OutputOptions out;
    out.force = args.force;
    out.fps = info.fps;
    if (args.frames > 0) out.frame_count = static_cast<std::size_t>(args.frames);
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
  if (args.fullscreen && args.present != "window") return report(bad_input("--fullscreen needs --present window"));
  if (args.present != "offscreen") {
    PresenterOptions shown;
    shown.fullscreen = args.fullscreen;
    shown.hide_cursor = args.fullscreen;  // a gallery screen shows no pointer
    auto presenter = open_presenter(args.present, shown);
    if (!presenter) return report(presenter.error());
    sink = std::make_unique<PresentSink>(std::move(presenter.value()), std::move(sink));
  }

  auto choice = open_renderer(args.renderer);
  if (!choice) return report(choice.error());
  if (args.renderer == "auto") {
    std::string passed;
    for (const std::string& reason : choice->passed_over) passed += "; " + reason;
    std::fprintf(stderr, "stfx: renderer %s chosen%s\n", choice->renderer->name(),
                 passed.empty() ? "" : (" (passed over: " + passed.substr(2) + ")").c_str());
  }
  // The software renderer is the CPU path itself: effects sample the rolling
  // buffer directly, no mirror.
  std::unique_ptr<Renderer> device;
  if (std::string(choice->renderer->name()) != "software") device = std::move(choice->renderer);
  options.device = device.get();

  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  options.stop = &g_stop;
  if (!args.quiet) std::fprintf(stderr, "stfx: running %s on %s\n", args.config.c_str(), info.description.c_str());
  VirtualClock virtual_clock;
  SteadyClock steady_clock;
  Clock& clock = args.virtual_clock ? static_cast<Clock&>(virtual_clock) : static_cast<Clock&>(steady_clock);
  auto stats = run_piece(*config, *source.value(), *sink, clock, make_presence, options);
  if (!stats) return report(stats.error());
  if (!args.quiet) {
    std::fprintf(stderr, "stfx: %lld frames in, %lld out, %lld dropped, %lld reloads%s%s\n",
                 static_cast<long long>(stats->frames_in), static_cast<long long>(stats->frames_out),
                 static_cast<long long>(stats->dropped), static_cast<long long>(stats->reloads),
                 args.output.empty() ? "" : ", written to ", args.output.c_str());
  }
  return kExitOk;
}

}  // namespace

Command add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArguments>();
  CLI::App* cmd = app.add_subcommand("run", "Run a piece: a config of scenes on a live or replayed source");
  cmd->add_option("config", args->config, "The piece's TOML config (see docs/config.md)")->required();
  cmd->add_option("--source", args->source, "Source spec instead of the config's (file:PATH?loop=1, virtual:NAME)");
  cmd->add_option("--presence", args->presence, "Presence instead of the config's: none, tracker, osc or script")
      ->check(CLI::IsMember({"none", "tracker", "osc", "script"}));
  auto* frames = cmd->add_option("--frames", args->frames, "Stop after N output frames")->check(CLI::PositiveNumber);
  cmd->add_option("--duration", args->duration, "Stop after this run time (30s, 2m, 1h)")->excludes(frames);
  cmd->add_flag("--virtual-clock", args->virtual_clock,
                "Run as fast as possible, each input frame advancing time by 1/fps (bit-identical replays)");
  cmd->add_option("-o,--output", args->output, "Write the output frames (image sequence or video); default: none");
  cmd->add_flag("--force", args->force, "Overwrite an existing output");
  cmd->add_flag("--hash", args->hashes, "Print a hash of every output frame on stdout");
  cmd->add_flag("-q,--quiet", args->quiet, "No status line");
  cmd->add_option("--renderer", args->renderer, "software (default) | gles | auto (the first that works here)");
  cmd->add_option("--present", args->present, "offscreen (default: no window) | window (an SDL2 window; Esc/q quits)")
      ->check(CLI::IsMember({"offscreen", "window"}));
  cmd->add_flag("--fullscreen", args->fullscreen, "With --present window: fullscreen on the desktop, no cursor");
  cmd->add_option("--threads", args->threads, "Render threads (0 = every core; default: the config's)")
      ->check(CLI::Range(0, 256));
  return {cmd, [args] { return run_command(*args); }};
}

}  // namespace stfx::cli
