// A piece: one loaded config made runnable. Owns one effect per scene (with
// its keyframe tracks bound to the effect's parameters), the timeline and the
// schedule, the intake that decides which input frames enter the rolling
// buffer, and the scratch frame of a crossfade; everything is allocated here,
// nothing per frame. The rolling buffer itself is the renderer's (software,
// GLES, VolumePro alike): the piece pushes frames into it and its effects
// sample it, all through the Renderer interface.
//
// Ownership: create() returns a unique_ptr the run loop owns; the renderer is
// borrowed and outlives every piece made with it. create() does not call the
// renderer (a reload builds pieces off the frame thread); the first ingest()
// (re)allocates its buffer unless adopt_buffer() kept the previous piece's:
// on a hot reload the past survives a config edit when the buffer's shape did
// not change.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/config.h"
#include "control/controller.h"
#include "core/result.h"
#include "live/easing.h"
#include "live/effect.h"
#include "live/frame_intake.h"

namespace stfx {

struct FrameReport {
  // The renderer failed this frame.
  std::optional<Error> failure;
  const std::string* scene = nullptr;  // what is showing (the idle scene's name or "black" when closed)
  const std::string* next = nullptr;   // fading in, or nullptr
  double weight = 0.0;
  bool open = true;
  const std::string* upcoming = nullptr;  // the scene after this one, or nullptr
  double upcoming_in = 0.0;               // seconds until it starts fading in
};

class Piece {
 public:
  // `format`: the source's (RGB). `renderer`: holds the rolling buffer and
  // samples every effect (borrowed). `memory_budget`: bytes the buffer and
  // the effects' maps may take (0: 75 % of physical RAM; run --memory-budget).
  static Result<std::unique_ptr<Piece>> create(const Config& config, const FrameFormat& format, Renderer& renderer,
                                               std::uint64_t memory_budget = 0);

  // One input frame into the renderer's rolling buffer (kept or skipped by
  // buffer.step, the first one prefilled): one slice per kept frame.
  // `camera`: the same frame as the camera's DMABUF (or nullptr): a renderer
  // that takes them imports it instead of the copy; once an import fails
  // (logged once), this piece copies every frame, that one included.
  Result<void> ingest(const Frame& frame, const DmabufFrame* camera = nullptr);
  // Frames the renderer took as DMABUF (the rest were copied).
  [[nodiscard]] std::int64_t imported_frames() const { return imported_frames_; }
  // The output frame at `seconds` of run time; `dt` since the previous one.
  // Requires at least one ingest(). `out` must be allocated to the format.
  FrameReport render(double seconds, double dt, const LocalTime& when, const PresenceSnapshot& presence, Frame& out);

  // Keeps `previous`'s rolling buffer (in the same renderer) when both have
  // the same shape.
  bool adopt_buffer(Piece& previous);

  [[nodiscard]] const Config& config() const { return config_; }
  // Frames the rolling buffer holds (0 until this piece's first ingest()
  // when it did not adopt a buffer), and how many it can.
  [[nodiscard]] int buffer_fill() const { return stale_ ? 0 : renderer_->depth(); }
  [[nodiscard]] int buffer_capacity() const { return intake_.options().capacity; }
  // The render's team size (render.threads, 0 resolved to every core).
  [[nodiscard]] int threads() const { return threads_; }
  // The effect of scene `index` (tests reach into Liquid Time's field).
  [[nodiscard]] Effect* effect(std::size_t index) { return scenes_[index].effect.get(); }

 private:
  struct BoundTrack {
    double* target = nullptr;
    Track track;
  };
  struct SceneRuntime {
    std::unique_ptr<Effect> effect;
    std::vector<BoundTrack> tracks;
    std::int64_t instance = -1;  // the timeline instance last rendered
  };
  Result<void> render_scene(SceneRuntime& scene, double scene_time, std::int64_t instance, double dt,
                            const PresenceSnapshot& presence, Frame& out);

  Config config_;
  FrameFormat format_;
  Renderer* renderer_ = nullptr;  // never null
  FrameIntake intake_;
  bool stale_ = true;  // the renderer does not hold this piece's buffer yet
  std::vector<SceneRuntime> scenes_;
  Timeline timeline_;
  Schedule schedule_;
  int idle_scene_ = -1;  // -1: black
  bool was_open_ = true;
  double closed_since_ = 0.0;
  std::int64_t closures_ = 0;
  int threads_ = 1;
  Frame incoming_;  // the scene fading in
  bool import_failed_ = false;
  std::int64_t imported_frames_ = 0;
  std::string black_ = "black";
};

}  // namespace stfx
