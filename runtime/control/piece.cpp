#include "control/piece.h"

#include <omp.h>

#include "core/memory_budget.h"
#include "io/map_image.h"
#include "live/liquid_time.h"
#include "live/plane_effect.h"
#include "live/time_map.h"
#include "sampling/resampler.h"

namespace stfx {
namespace {

Result<std::unique_ptr<Effect>> make_effect(const Config& config, const SceneConfig& scene, const FrameFormat& format,
                                            MemoryBudget& budget) {
  const int w = format.width;
  const int h = format.height;
  const int capacity = config.buffer.frames;
  const std::string where = config.path + ": scene " + scene.name + ": ";
  auto fail = [&](const Error& e) -> Error { return Error{e.kind, where + e.message}; };
  if (scene.effect == "passthrough") return std::unique_ptr<Effect>(std::make_unique<PassthroughEffect>());
  if (scene.effect == "planes") {
    auto interp = parse_interpolation(config.render.interpolation);
    if (!interp) return fail(interp.error());
    auto e = PlaneEffect::create(scene.planes, *interp, w, h, capacity);
    if (!e) return fail(e.error());
    return std::unique_ptr<Effect>(std::move(e.value()));
  }
  if (scene.effect == "time-map") {
    GreyMap map;
    if (!scene.time_map.image.empty()) {
      auto loaded = load_map_image(scene.time_map.image, budget);
      if (!loaded) return fail(loaded.error());
      map = std::move(loaded.value());
    }
    auto e = TimeMapEffect::create(scene.time_map, &map, w, h, capacity);
    if (!e) return fail(e.error());
    return std::unique_ptr<Effect>(std::move(e.value()));
  }
  if (scene.effect == "liquid-time") {
    auto e = LiquidTimeEffect::create(scene.liquid, w, h, capacity);
    if (!e) return fail(e.error());
    return std::unique_ptr<Effect>(std::move(e.value()));
  }
  return bad_input(where + "unknown effect \"" + scene.effect + "\"");
}

}  // namespace

Result<std::unique_ptr<Piece>> Piece::create(const Config& config, const FrameFormat& format) {
  auto piece = std::make_unique<Piece>();
  Piece& p = *piece;
  p.config_ = config;
  p.format_ = format;
  MemoryBudget budget = MemoryBudget::from_physical_ram();
  auto buffer = LiveVolume::create(format, {config.buffer.frames, config.buffer.step, config.buffer.prefill}, budget);
  if (!buffer) return buffer.error();
  p.buffer_ = std::move(buffer.value());
  for (const SceneConfig& scene : config.scenes) {
    auto effect = make_effect(config, scene, format, budget);
    if (!effect) return effect.error();
    SceneRuntime runtime;
    runtime.effect = std::move(effect.value());
    for (const EaseTrack& animate : scene.animate) {
      double* target = runtime.effect->param(animate.param);
      if (target == nullptr) {
        return bad_input(config.path + ": scene " + scene.name + ": " + scene.effect + " has no parameter " +
                         animate.param + " to animate");
      }
      auto track = Track::create(animate);
      if (!track)
        return Error{track.error().kind, config.path + ": scene " + scene.name + ": " + track.error().message};
      runtime.tracks.push_back({target, std::move(track.value())});
    }
    p.scenes_.push_back(std::move(runtime));
  }
  auto timeline = Timeline::create(config);
  if (!timeline) return timeline.error();
  p.timeline_ = std::move(timeline.value());
  auto schedule = Schedule::create(config.schedule);
  if (!schedule) return Error{schedule.error().kind, config.path + ": " + schedule.error().message};
  p.schedule_ = std::move(schedule.value());
  if (config.schedule.idle != "black") {
    for (std::size_t k = 0; k < config.scenes.size(); ++k) {
      if (config.scenes[k].name == config.schedule.idle) p.idle_scene_ = static_cast<int>(k);
    }
    if (p.idle_scene_ < 0) return bad_input(config.path + ": schedule.idle names no scene: " + config.schedule.idle);
  }
  p.threads_ = config.render.threads > 0 ? config.render.threads : std::max(1, omp_get_max_threads());
  p.incoming_.allocate(format);
  return piece;
}

bool Piece::adopt_buffer(Piece& previous) {
  if (previous.format_ != format_ || previous.buffer_.capacity() != buffer_.capacity() ||
      previous.buffer_.step() != buffer_.step() || previous.buffer_.empty()) {
    return false;
  }
  buffer_ = std::move(previous.buffer_);
  return true;
}

void Piece::render_scene(SceneRuntime& scene, double scene_time, std::int64_t instance, double dt,
                         const PresenceSnapshot& presence, Frame& out) {
  if (scene.instance != instance) {
    scene.effect->reset();
    scene.instance = instance;
  }
  for (BoundTrack& bound : scene.tracks) *bound.target = bound.track.at(scene_time);
  const RenderContext ctx{buffer_, scene_time, dt, presence, threads_};
  scene.effect->render(ctx, out);
}

FrameReport Piece::render(double seconds, double dt, const LocalTime& when, const PresenceSnapshot& presence,
                          Frame& out) {
  FrameReport report;
  const bool open = schedule_.is_open(when);
  if (!open) {
    if (was_open_) {
      closed_since_ = seconds;
      ++closures_;
    }
    was_open_ = false;
    report.open = false;
    if (idle_scene_ < 0) {
      fill(out, 0, 0, 0);
      report.scene = &black_;
      return report;
    }
    // A fresh instance per closure: the idle scene starts over each evening.
    render_scene(scenes_[static_cast<std::size_t>(idle_scene_)], seconds - closed_since_, -2 - closures_, dt, presence,
                 out);
    report.scene = &config_.scenes[static_cast<std::size_t>(idle_scene_)].name;
    return report;
  }
  was_open_ = true;
  const TimelinePoint point = timeline_.at(seconds);
  SceneRuntime& current = scenes_[static_cast<std::size_t>(point.scene)];
  render_scene(current, point.scene_time, point.instance, dt, presence, out);
  report.scene = &config_.scenes[static_cast<std::size_t>(point.scene)].name;
  if (point.next >= 0 && point.next != point.scene) {
    render_scene(scenes_[static_cast<std::size_t>(point.next)], point.next_time, point.next_instance, dt, presence,
                 incoming_);
    crossfade(out, incoming_, point.weight, out, threads_);
    report.next = &config_.scenes[static_cast<std::size_t>(point.next)].name;
    report.weight = point.weight;
  }
  return report;
}

}  // namespace stfx
