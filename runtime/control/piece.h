// A piece: one loaded config made runnable. Owns the rolling buffer, one
// effect per scene (with its keyframe tracks bound to the effect's
// parameters), the timeline and the schedule, and the scratch frames of a
// crossfade; everything is allocated here, nothing per frame.
//
// Ownership: create() returns a unique_ptr the run loop owns; adopt_buffer()
// moves the previous piece's rolling buffer in on a hot reload, so the past
// survives a config edit when the buffer's shape did not change.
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
#include "live/live_volume.h"

namespace stfx {

struct FrameReport {
  // A device renderer failed this frame (the CPU path cannot fail).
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
  // `format`: the source's (RGB). `threads`: 0 = every core.
  // `device`: a device renderer the effects sample through (borrowed, must
  // outlive the piece), or nullptr for the CPU path.
  // `memory_budget`: bytes the buffer and the effects' maps may take (0: 75 %
  // of physical RAM; run --memory-budget).
  static Result<std::unique_ptr<Piece>> create(const Config& config, const FrameFormat& format,
                                               Renderer* device = nullptr, std::uint64_t memory_budget = 0);

  // One input frame into the rolling buffer (kept or skipped by buffer.step),
  // mirrored to the device renderer: one slice per kept frame. `camera`: the
  // same frame as the camera's DMABUF (or nullptr): a device that takes them
  // imports it instead of the copy; once an import fails (logged once), this
  // piece copies every frame, that one included.
  Result<void> ingest(const Frame& frame, const DmabufFrame* camera = nullptr);
  // Frames the device took as DMABUF (the rest were copied).
  [[nodiscard]] std::int64_t imported_frames() const { return imported_frames_; }
  // The output frame at `seconds` of run time; `dt` since the previous one.
  // Requires at least one ingest(). `out` must be allocated to the format.
  FrameReport render(double seconds, double dt, const LocalTime& when, const PresenceSnapshot& presence, Frame& out);

  // Takes `previous`'s rolling buffer when both have the same shape.
  bool adopt_buffer(Piece& previous);

  [[nodiscard]] const Config& config() const { return config_; }
  [[nodiscard]] const LiveVolume& buffer() const { return buffer_; }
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
  LiveVolume buffer_;
  std::vector<SceneRuntime> scenes_;
  Timeline timeline_;
  Schedule schedule_;
  int idle_scene_ = -1;  // -1: black
  bool was_open_ = true;
  double closed_since_ = 0.0;
  std::int64_t closures_ = 0;
  int threads_ = 1;
  Frame incoming_;  // the scene fading in
  Renderer* device_ = nullptr;
  bool device_stale_ = true;  // the device does not hold this buffer's frames yet
  bool import_failed_ = false;
  std::int64_t imported_frames_ = 0;
  std::string black_ = "black";
};

}  // namespace stfx
