#include "control/piece.h"

#include <omp.h>
#include <spdlog/spdlog.h>

#include "core/memory_budget.h"
#include "geometry/surface_file.h"
#include "io/map_image.h"
#include "live/liquid_time.h"
#include "live/plane_effect.h"
#include "live/surface_effect.h"
#include "live/time_map.h"
#include "live/visitor_effect.h"
#include "sampling/resampler.h"

namespace stfx {
namespace {

// The time map with its image (when it has one) loaded against the budget.
Result<std::unique_ptr<Effect>> make_time_map(const TimeMapConfig& config, int w, int h, int capacity,
                                              MemoryBudget& budget) {
  GreyMap map;
  if (!config.image.empty()) {
    auto loaded = load_map_image(config.image, budget);
    if (!loaded) return loaded.error();
    map = std::move(loaded.value());
  }
  auto e = TimeMapEffect::create(config, &map, w, h, capacity);
  if (!e) return e.error();
  return std::unique_ptr<Effect>(std::move(e.value()));
}

Result<std::unique_ptr<Effect>> make_effect(const Config& config, const SceneConfig& scene, const FrameFormat& format,
                                            MemoryBudget& budget) {
  const int w = format.width;
  const int h = format.height;
  const int capacity = config.buffer.frames;
  const std::string where = config.path + ": scene " + scene.name + ": ";
  auto fail = [&](const Error& e) -> Error { return Error{e.kind, where + e.message}; };
  switch (scene.effect) {
    case EffectKind::Passthrough:
      return std::unique_ptr<Effect>(std::make_unique<PassthroughEffect>());
    case EffectKind::Planes: {
      auto e = PlaneEffect::create(scene.planes, config.render.interpolation, w, h, capacity);
      if (!e) return fail(e.error());
      return std::unique_ptr<Effect>(std::move(e.value()));
    }
    case EffectKind::TimeMap: {
      auto e = make_time_map(scene.time_map, w, h, capacity, budget);
      if (!e) return fail(e.error());
      return e;
    }
    case EffectKind::LiquidTime: {
      auto e = LiquidTimeEffect::create(scene.liquid, w, h, capacity);
      if (!e) return fail(e.error());
      return std::unique_ptr<Effect>(std::move(e.value()));
    }
    case EffectKind::Surface: {
      auto file = read_surface_file(scene.surface.file, budget);
      if (!file) return file.error();  // names the surface file, line and column
      auto e = SurfaceEffect::create(scene.surface, std::move(*file), config.render.interpolation, w, h, capacity);
      if (!e) return fail(e.error());
      return std::unique_ptr<Effect>(std::move(e.value()));
    }
    case EffectKind::Visitors: {
      STFX_TRY(budget.reserve(VisitorEffect::bytes_needed(scene.visitors, w, h, config.buffer.step),
                              "scene " + scene.name + ": the visitor effect's layer"));
      auto e = VisitorEffect::create(scene.visitors, w, h, capacity, config.buffer.step);
      if (!e) return fail(e.error());
      return std::unique_ptr<Effect>(std::move(e.value()));
    }
  }
  return internal_error(where + "an effect without a maker");
}

}  // namespace

Result<std::unique_ptr<Piece>> Piece::create(const Config& config, const FrameFormat& format, Renderer& renderer,
                                             std::uint64_t memory_budget) {
  if (format.model != ColourModel::Rgb) {
    return internal_error("rolling buffer: the live pipeline works in RGB, got " + to_string(format.model));
  }
  if (config.buffer.frames < 2) return bad_input("buffer.frames must be at least 2");
  if (config.buffer.step < 1) return bad_input("buffer.step must be at least 1");
  auto piece = std::make_unique<Piece>();
  Piece& p = *piece;
  p.renderer_ = &renderer;
  p.config_ = config;
  p.format_ = format;
  p.intake_ = FrameIntake({config.buffer.frames, config.buffer.step, config.buffer.prefill});
  MemoryBudget budget = memory_budget > 0 ? MemoryBudget(memory_budget) : MemoryBudget::from_physical_ram();
  // The renderer holds the buffer (in main memory for software): it counts
  // against the budget before the effects' maps are loaded.
  const auto ring_bytes = Volume::bytes_needed(format.plane(0), static_cast<std::uint64_t>(config.buffer.frames));
  if (!ring_bytes) return bad_input("rolling buffer: its size overflows");
  STFX_TRY(budget.reserve(*ring_bytes, "rolling buffer"));
  for (const SceneConfig& scene : config.scenes) {
    auto effect = make_effect(config, scene, format, budget);
    if (!effect) return effect.error();
    SceneRuntime runtime;
    runtime.effect = std::move(effect.value());
    for (const EaseTrack& animate : scene.animate) {
      double* target = runtime.effect->param(animate.param);
      if (target == nullptr) {
        return bad_input(config.path + ": scene " + scene.name + ": " +
                         std::string(name_of<EffectKind>(kEffectKinds, scene.effect)) + " has no parameter " +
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
  if (previous.renderer_ != renderer_ || previous.stale_ || previous.format_ != format_ ||
      previous.buffer_capacity() != buffer_capacity() || previous.intake_.options().step != intake_.options().step) {
    return false;
  }
  intake_ = previous.intake_;  // the step keeps its phase
  stale_ = false;
  previous.stale_ = true;  // the buffer is this piece's now
  return true;
}

Result<void> Piece::ingest(const Frame& frame, const DmabufFrame* camera) {
  if (stale_) {
    // At start, and after a reload that changed the buffer's shape: not on
    // the per-frame path.
    STFX_TRY(renderer_->allocate(format_.plane(0), buffer_capacity()));
    stale_ = false;
  }
  const int copies = intake_.copies_of_next(renderer_->depth());
  if (copies == 0) return {};
  if (copies == 1 && camera != nullptr && !import_failed_) {
    auto imported = renderer_->push_dmabuf(*camera);
    if (imported) {
      ++imported_frames_;
      return {};
    }
    spdlog::warn("{}: camera frames are copied from now on: {}", renderer_->name(), imported.error().message);
    import_failed_ = true;
  }
  for (int k = 0; k < copies; ++k) STFX_TRY(renderer_->push(frame.planes[0].pixels.data()));
  return {};
}

Result<void> Piece::render_scene(SceneRuntime& scene, double scene_time, std::int64_t instance, double dt,
                                 const PresenceSnapshot& presence, Frame& out) {
  if (scene.instance != instance) {
    scene.effect->reset();
    scene.instance = instance;
  }
  for (BoundTrack& bound : scene.tracks) *bound.target = bound.track.at(scene_time);
  const RenderContext ctx{*renderer_, scene_time, dt, presence, threads_};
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
