// Choosing an object in `stfx preview` (issue 18): while the right half shows
// one whole frame of the clip (a plane at a whole frame t, untilted), the
// left button drags a box round the object there and Shift+left one round
// what is not the object; u takes the last box back. The boxes are seeds as
// `stfx segment --box` / `--exclude-box` takes them, saved by p as a seeds
// file (segment/seeds.h) for `stfx segment --seeds`.
#pragma once

#include <optional>
#include <vector>

#include "geometry/surface.h"
#include "segment/seeds.h"
#include "stv/frame.h"

namespace stfx::cli {

// The frame a surface shows whole: a plane through pixel centres (x, y) at a
// whole t in [0, depth), with the frame's own axes; nullopt otherwise.
std::optional<int> frame_shown(const Surface& surface, int depth);

class SeedPicker {
 public:
  SeedPicker(int width, int height) : width_(width), height_(height) {}
  // A press at (x, y) of the slice; false (and nothing starts) when it shows
  // no whole frame.
  bool press(double x, double y, bool exclude, std::optional<int> frame);
  // True while a box is being dragged (the window redraws it).
  bool drag(double x, double y);
  [[nodiscard]] bool dragging() const { return dragging_; }
  // Ends the drag: the seed it made, when the box is at least 2 x 2 pixels.
  std::optional<Seed> release();
  // Takes the last seed back; false when there is none.
  bool undo();
  [[nodiscard]] const std::vector<Seed>& seeds() const { return seeds_; }
  // The seeds of `frame` (green: the object, red: not) and the box being
  // dragged (yellow) over the slice, which starts at column `x_offset` of
  // `shown` (RGB).
  void draw(Frame& shown, int x_offset, std::optional<int> frame) const;

 private:
  [[nodiscard]] Seed box_of_drag() const;

  int width_ = 0;
  int height_ = 0;
  bool dragging_ = false;
  bool exclude_ = false;
  int frame_ = 0;
  double x0_ = 0, y0_ = 0, x1_ = 0, y1_ = 0;
  std::vector<Seed> seeds_;
};

}  // namespace stfx::cli
