// Output frames of an object effect (issue 18; the rule is
// segment/object_effect.h): frame k with the object's own place filled from
// the clean plate, then the effect's copies of the object painted over it.
// Where the last copy lands opaque (weight 1: its value replaces what is
// under it), neither the plate nor the copies before it are made.
//
// The clean plate (segment/local_plate.h), per pixel: the same scene point
// at the nearest times (k, k - 1, k + 1, k - 2, ...) where the mask, grown
// by `margin` pixels, leaves it free: the lower median of the first
// `plate_samples` such samples, per channel. A pixel never free keeps the
// frame's own value (counted).
//
// Edges are feathered (OpenCV's morphology and box filter): a copy of the
// object is opaque from `feather` + 1 pixels inside its mask and fades to 0
// at its edge, so nothing of it shows outside; the plate covers the
// object's place and `feather` + 1 pixels round it, and fades out over the
// next 2 * `feather` + 1. A copy from frame s lands where the object was in
// the scene at s: through between(s, k) when the camera moves, resampled
// linearly unless that is a whole-pixel shift (whole_pixel_shift).
//
// Ownership: the compositor borrows the volume, the mask and the motion;
// they must outlive it. It owns its scratch (claimed from the budget at
// create(), for the budget's life). Per frame it works in the object's box
// only, and a copy's alpha is made once per source frame while it is in use.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/memory_budget.h"
#include "core/result.h"
#include "segment/camera_motion.h"
#include "segment/local_plate.h"
#include "segment/object_effect.h"
#include "stv/volume.h"

namespace stfx {

struct CompositorOptions {
  int feather = 1;        // pixels of each edge's ramp (0: hard edges)
  int margin = 2;         // pixels round the mask that are not free for the plate
  int plate_samples = 3;  // free samples the plate's median takes (3: one outlier is outvoted)
  int threads = 1;
};

struct CompositorStats {
  std::size_t never_free = 0;  // plate pixels that found no free sample (kept as they were)
};

class ObjectCompositor {
 public:
  // `mask`: one byte per pixel of each of the volume's frames (>= 128: the
  // object). BadInput when the sizes differ or the options are out of range.
  static Result<ObjectCompositor> create(const VolumeView& volume, std::span<const std::uint8_t> mask,
                                         const CameraMotion& motion, const CompositorOptions& options,
                                         MemoryBudget& budget);

  ObjectCompositor(ObjectCompositor&&) noexcept = default;
  ObjectCompositor& operator=(ObjectCompositor&&) noexcept = default;
  ObjectCompositor(const ObjectCompositor&) = delete;
  ObjectCompositor& operator=(const ObjectCompositor&) = delete;
  ~ObjectCompositor() = default;

  // Output frame k (rows packed, channels interleaved: width * height *
  // channels bytes) of `effect` into `out`.
  void compose(const ObjectEffect& effect, const ObjectSpan& span, int k, std::uint8_t* out);

  // Frame k with the object's place filled from the plate (remove).
  void background(int k, std::uint8_t* out);

  // Paints `image` (the volume's frame layout, rows packed) over `out`
  // where `alpha` (one byte per pixel, 255 opaque) says: a copy sampled
  // elsewhere (the surface effect's).
  void paint(const std::uint8_t* image, const std::uint8_t* alpha, std::uint8_t* out) const;

  [[nodiscard]] const CompositorStats& stats() const { return stats_; }

 private:
  struct Box {
    int x = 0;
    int y = 0;
    int width = 0;
    int height = 0;
    [[nodiscard]] bool empty() const { return width <= 0 || height <= 0; }
  };
  // A copy's alpha of one source frame, within its box (the object's box
  // grown by feather + 1): copies of one frame are reused (standstill, echo).
  struct CachedAlpha {
    int source = -1;
    std::uint64_t used = 0;
    Box box;
    std::vector<std::uint8_t> alpha;
  };

  ObjectCompositor() = default;
  // background(), less the pixels opaque_ marks when `skip_opaque`.
  void fill_plate(int k, bool skip_opaque, std::uint8_t* out);
  // The copy of frame `source` painted over output frame k at `opacity`
  // (less the pixels opaque_ marks when `skip_opaque`).
  void paste(int source, int k, float opacity, bool skip_opaque, std::uint8_t* out);
  // opaque_ set where the opaque copy of `source` lands on frame k with
  // weight 1 (its value replaces what is under it), over opaque_box_;
  // clear_opaque() zeroes it again.
  void mark_opaque(int source, int k);
  void clear_opaque();
  // What paste and mark_opaque share: one walk over where the copy lands,
  // so that both see the same taps and weights.
  enum class Walk { Paint, PaintUncovered, Mark };
  void walk(int source, int k, float opacity, Walk mode, std::uint8_t* out);
  const CachedAlpha& alpha_of(int source);
  [[nodiscard]] Box grown(const Box& box, int by) const;

  VolumeView volume_;
  std::span<const std::uint8_t> mask_;
  const CameraMotion* motion_ = nullptr;
  CompositorOptions options_;
  std::vector<std::uint8_t> blocked_;  // the mask grown by margin, every frame
  std::vector<Box> boxes_;             // the object's box per frame (empty where it is absent)
  std::vector<std::uint8_t> cover_;    // scratch: the plate's cover over its box
  std::vector<std::uint8_t> work_;     // scratch: a grown or shrunk mask over a box
  std::vector<std::uint8_t> opaque_;   // per pixel: 1 under the last copy's opaque part (mark_opaque)
  Box opaque_box_;                     // where opaque_ may be set
  std::vector<PlateSampler::Point> points_;
  std::vector<std::uint8_t> values_;
  std::vector<std::uint8_t> found_;
  std::array<CachedAlpha, kMaxObjectLayers + 1> cache_;
  std::uint64_t uses_ = 0;
  std::unique_ptr<PlateSampler> plate_;  // reads blocked_
  CompositorStats stats_;
};

// `mask` (depth frames of width x height) resized to plane_width x
// plane_height per frame, averaging (OpenCV's INTER_AREA): a YUV clip's
// chroma planes' mask.
std::vector<std::uint8_t> resize_mask(std::span<const std::uint8_t> mask, int width, int height, int depth,
                                      int plane_width, int plane_height);

}  // namespace stfx
