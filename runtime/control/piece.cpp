#include "control/piece.h"

#include <omp.h>
#include <spdlog/spdlog.h>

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

Result<std::unique_ptr<Piece>> Piece::create(const Config& config, const FrameFormat& format, Renderer* device,
                                             std::uint64_t memory_budget) {
  auto piece = std::make_unique<Piece>();
  Piece& p = *piece;
  p.device_ = device;
  p.config_ = config;
  p.format_ = format;
  MemoryBudget budget = memory_budget > 0 ? MemoryBudget(memory_budget) : MemoryBudget::from_physical_ram();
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
  // The device already mirrors that buffer when it is the same device.
  device_stale_ = previous.device_ != device_ || previous.device_stale_;
  return true;
}

Result<void> Piece::ingest(const Frame& frame, const DmabufFrame* camera) {
  const bool kept = buffer_.offer(frame);
  if (device_ == nullptr) return {};
  if (device_stale_) {
    // (Re)fill the device from the buffer, oldest first: at start, and after a
    // reload that changed the buffer's shape. Not on the per-frame path.
    STFX_TRY(device_->allocate(format_.plane(0), buffer_.capacity()));
    for (int age = buffer_.size() - 1; age >= 0; --age) STFX_TRY(device_->push(buffer_.frame_by_age(age)));
    device_stale_ = false;
    return {};
  }
  if (!kept) return {};
  if (camera != nullptr && !import_failed_) {
    auto imported = device_->push_dmabuf(*camera);
    if (imported) {
      ++imported_frames_;
      return {};
    }
    spdlog::warn("{}: camera frames are copied from now on: {}", device_->name(), imported.error().message);
    import_failed_ = true;
  }
  return device_->push(buffer_.frame_by_age(0));
}

Result<void> Piece::render_scene(SceneRuntime& scene, double scene_time, std::int64_t instance, double dt,
                                 const PresenceSnapshot& presence, Frame& out) {
  if (scene.instance != instance) {
    scene.effect->reset();
    scene.instance = instance;
  }
  for (BoundTrack& bound : scene.tracks) *bound.target = bound.track.at(scene_time);
  const RenderContext ctx{buffer_, scene_time, dt, presence, threads_, device_};
  return scene.effect->render(ctx, out);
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
    auto done = render_scene(scenes_[static_cast<std::size_t>(idle_scene_)], seconds - closed_since_, -2 - closures_,
                             dt, presence, out);
    if (!done) report.failure = done.error();
    report.scene = &config_.scenes[static_cast<std::size_t>(idle_scene_)].name;
    return report;
  }
  was_open_ = true;
  const TimelinePoint point = timeline_.at(seconds);
  SceneRuntime& current = scenes_[static_cast<std::size_t>(point.scene)];
  if (auto done = render_scene(current, point.scene_time, point.instance, dt, presence, out); !done) {
    report.failure = done.error();
    return report;
  }
  report.scene = &config_.scenes[static_cast<std::size_t>(point.scene)].name;
  if (point.upcoming >= 0 && point.upcoming != point.scene) {
    report.upcoming = &config_.scenes[static_cast<std::size_t>(point.upcoming)].name;
    report.upcoming_in = point.upcoming_in;
  }
  if (point.next >= 0 && point.next != point.scene) {
    if (auto done = render_scene(scenes_[static_cast<std::size_t>(point.next)], point.next_time, point.next_instance,
                                 dt, presence, incoming_);
        !done) {
      report.failure = done.error();
      return report;
    }
    crossfade(out, incoming_, point.weight, out, threads_);
    report.next = &config_.scenes[static_cast<std::size_t>(point.next)].name;
    report.weight = point.weight;
  }
  return report;
}

}  // namespace stfx
