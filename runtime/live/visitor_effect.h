// Effects on each tracked visitor (issue 18's live part): the presence
// tracker's blobs are the spatio-temporal objects, and each one is frozen,
// echoed or removed while the rest of the image plays on, healing back as
// Liquid Time does once nothing holds a place.
//
// The output is the newest frame with a layer painted over it at a per-pixel
// opacity a (a field at 1/field_divisor of the frame, upsampled
// bilinearly): out = live (1 - a) + layer a, integer and exact at a = 0 and 1,
// so where nothing happens the output is the newest frame bit for bit.
//   freeze  the layer holds statues: `after` seconds after a visitor is first
//           seen (and every `every` seconds while they stay) their footprint
//           of the newest frame is copied into it at opacity 1. A statue stays
//           whole `hold` seconds, then its opacity heals as exp(-t / relax).
//           The live visitor is shown over their own statues.
//   echo    the layer is the rolling buffer sampled at a per-cell delay: copy
//           j (1..K) of each visitor shows the buffer j * D frames back inside
//           the footprint the visitor had then, at opacity (K + 1 - j) /
//           (K + 1), as the offline echo:K,D. The live visitor is on top.
//           Opacity eases in with `attack` and out with `relax`; a place
//           that heals keeps the image it last showed (its delay grows with
//           the buffer) while it fades.
//   remove  the layer is a clean plate: each pixel the newest frame's while
//           no footprint (grown by a field cell) covers it and its opacity
//           is 0, held while a visitor stands there. A footprint's opacity
//           eases to 1 with `attack` and heals with `relax` once they leave.
//           A visitor who was there from the scene's first frame has no plate
//           behind them (the plate starts from that frame).
//
// A visitor's footprint is their blob's box (Visitor::width/height, from the
// tracker) or, for point sources, a box of the config's size and aspect,
// grown by the margin. Echo counts one output frame per buffer frame times
// the buffer's step (the normal one-render-per-input-frame loop).
//
// All memory is allocated by create(); render() allocates nothing.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "core/result.h"
#include "live/cell_field.h"
#include "live/effect.h"
#include "live/visitor_settings.h"

namespace stfx {

class VisitorEffect final : public Effect {
 public:
  // `step`: the rolling buffer keeps one input frame in `step`.
  static Result<std::unique_ptr<VisitorEffect>> create(const VisitorEffectConfig& config, int width, int height,
                                                       int capacity, int step = 1);
  // What create() allocates for this config, for the memory budget.
  [[nodiscard]] static std::uint64_t bytes_needed(const VisitorEffectConfig& config, int width, int height,
                                                  int step = 1);
  Result<void> render(const RenderContext& ctx, Frame& out) override;
  void reset() override;
  double* param(const std::string& name) override;

  // The layer's opacity shown at a normalised position (0..1, bilinear, as
  // the last render() drew it): for tests and the status page.
  [[nodiscard]] double opacity_at(double x, double y) const;

 private:
  struct Box {  // pixels, [x0, x1) x [y0, y1)
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  };
  struct Clock {  // freeze: when a visitor's statues are due
    std::int32_t id = 0;
    bool used = false;
    double last_seen = 0.0;
    double next_statue = 0.0;
  };
  static constexpr double kNever = std::numeric_limits<double>::infinity();

  [[nodiscard]] Box footprint(const Visitor& v) const;
  // Cells whose centre lies in `box`: [cx0, cx1) x [cy0, cy1).
  void cells_of(const Box& box, int& cx0, int& cy0, int& cx1, int& cy1) const;
  void mark_covered(const PresenceSnapshot& presence);
  void take_statues(const RenderContext& ctx, const Frame& live);
  void step_freeze(double now, double dt);
  void step_echo(const PresenceSnapshot& presence, double dt);
  void step_remove(double dt);
  // The share of the way to its target an opacity (and the plate) moves in
  // dt seconds: rising (attack) and healing (relax).
  [[nodiscard]] double sink_rate(double dt) const;
  [[nodiscard]] double heal_rate(double dt) const;
  void blend(Frame& out, int threads, int plate_rate);

  VisitorEffectConfig config_;
  int width_ = 0;
  int height_ = 0;
  int capacity_ = 0;
  int step_ = 1;
  int divisor_ = 4;
  int field_w_ = 0;
  int field_h_ = 0;
  int max_threads_ = 1;
  std::vector<float> alpha_;           // per cell: the layer's opacity (before the live visitor goes on top)
  std::vector<float> target_;          // echo: this frame's opacity to ease toward
  std::vector<float> cell_delay_;      // echo: frames back the cell shows
  std::vector<double> hold_until_;     // freeze: scene time a cell's statue starts to heal
  std::vector<std::uint8_t> covered_;  // a current visitor's footprint covers the cell
  std::vector<std::uint8_t> guard_;    // covered grown by one cell (remove: the plate does not follow there)
  std::vector<float> shown_;           // the opacity drawn: alpha_, 0 under the live visitor (freeze, echo)
  std::vector<float> row_peak_;        // per field row: the largest shown_ (0: the row is the newest frame)
  CellColumns columns_;                // per output column: its bilinear pair of cells
  std::vector<float> delays_;          // echo: width x height, what the renderer samples
  Frame layer_;                        // statues, the sampled echoes or the clean plate
  bool plate_valid_ = false;
  std::array<Clock, PresenceSnapshot::kMaxVisitors> clocks_{};
  // echo: the footprints of past output frames, a ring of frames x kMaxVisitors.
  std::vector<Box> history_;
  std::vector<int> history_count_;
  int history_head_ = 0;  // slot of the newest
  int history_filled_ = 0;
};

}  // namespace stfx
