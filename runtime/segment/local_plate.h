// The clean plate at one frame (issue 18): per pixel, the same scene point
// at the nearest times where it is free of the object, the lower median of
// the first `samples` such values per channel. Frames are visited k, then
// k - s, k + s, k - 2s, ... for a stride s (a wider window for the same
// cost). A fixed camera reads the same pixel; a moving one the point its
// homography maps to (segment/camera_motion.h), sampled linearly, or the
// whole pixel where the homography is a whole-pixel shift; a point outside
// a frame is not a sample.
//
// Ownership: borrows the volume, the blocked mask and the motion; they must
// outlive it. sample() and fill() allocate nothing and may run on many
// threads at once after begin_frame().
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "segment/camera_motion.h"
#include "stv/volume.h"

namespace stfx {

class PlateSampler {
 public:
  static constexpr int kMostSamples = 31;
  static constexpr int kMostChannels = 4;
  // The moving camera's mosaic covers at most this many frames' area.
  static constexpr int kMosaicFrames = 4;
  // At most what a sampler of the volume allocates for its blocked runs
  // (beside its scratch for sample_points), for the memory budget.
  [[nodiscard]] static std::uint64_t runs_bytes(const VolumeView& volume, bool moving) {
    return static_cast<std::uint64_t>(volume.width) * static_cast<std::uint64_t>(volume.height) *
           (sizeof(int) * 2 + 1 + (moving ? sizeof(std::uint64_t) : 0)) * (moving ? kMosaicFrames : 1);
  }

  // The most sample_points() keeps per point asked for, for the memory
  // budget: the frame-by-frame visit's samples, counts and list, or the
  // mosaic's slots (frame, order, taken, value).
  [[nodiscard]] static std::uint64_t points_bytes(int samples, int channels) {
    const auto c = static_cast<std::uint64_t>(std::max(1, channels));
    const auto slots = static_cast<std::uint64_t>(std::clamp(samples, 1, kMostSamples));
    const std::uint64_t by_frame = kMostSamples * c + 1 + sizeof(std::uint32_t);
    const std::uint64_t by_mosaic = slots * (sizeof(int) + sizeof(std::uint32_t) + 1 + c) + 1;
    return std::max(by_frame, by_mosaic);
  }

  // `blocked`: empty (every pixel free) or one byte per pixel of every
  // frame, nonzero where the pixel is not free. `samples` is clamped to
  // 1..kMostSamples, `stride` to 1 or more.
  PlateSampler(const VolumeView& volume, std::span<const std::uint8_t> blocked, const CameraMotion& motion, int samples,
               int stride = 1);

  // Prepares the frame the samples are for (its homographies to the others).
  void begin_frame(int k);

  // The plate at (x, y) of the frame into `value` (channels bytes); false
  // when no frame has the point free (`value` untouched).
  bool sample(int x, int y, std::uint8_t* value) const;

  // The whole frame's plate, rows packed; a pixel without a free sample
  // takes the frame's own value. Returns how many did.
  std::size_t fill(std::uint8_t* out, int threads) const;

  // The plate at many points at once (as sample(), frame by frame: each
  // frame's rows are read in order, not the clip's frames per point):
  // values[i * channels ...] and found[i] (0: no free sample, the value
  // untouched). Returns how many found none. Its scratch grows to the
  // largest count asked for, then is reused: at most points_bytes() a point.
  struct Point {
    int x;
    int y;
  };
  std::size_t sample_points(std::span<const Point> points, std::uint8_t* values, std::uint8_t* found, int threads);

 private:
  VolumeView volume_;
  std::span<const std::uint8_t> blocked_;
  const CameraMotion* motion_;
  int samples_;
  int stride_;
  int frame_ = 0;
  std::vector<Homography> from_frame_;            // between(frame_, j) for every j
  std::vector<std::optional<PixelShift>> shift_;  // the same as a whole-pixel shift, where it is one
  // The frames a point at `run` (a pixel of a fixed camera, a point of the
  // moving camera's mosaic) is sought in, nearest first (k, k - 1, k + 1,
  // ...): outside its one blocked run, jumped over; or, for a mosaic point
  // blocked more than once within kBitsFrames frames (its run_bits_), the
  // frames between its runs too (an object's edge flickers in and out of a
  // point), less the blocked ones.
  class FrameOrder {
   public:
    FrameOrder(const PlateSampler& sampler, std::size_t run);
    int next();  // the next frame; -1 when none is left

   private:
    [[nodiscard]] int free_below(int t) const { return first_ >= 0 && t >= first_ && t <= last_ ? first_ - 1 : t; }
    [[nodiscard]] int free_above(int t) const { return first_ >= 0 && t >= first_ && t <= last_ ? last_ + 1 : t; }
    int frame_;
    int depth_;
    int first_;
    int last_;
    bool one_run_;
    std::uint64_t bits_;
    int below_ = 0;
    int above_ = 0;
    int step_ = 0;
  };
  // The samples at (x, y) from the frames FrameOrder gives for `run`; a
  // moving camera still checks each frame it takes (free_at()).
  bool sample_runs(int x, int y, std::size_t run, std::uint8_t* value) const;
  // The first samples_ frames FrameOrder gives for `run`, into `out`; how many.
  int candidates(std::size_t run, int* out) const;
  // sample_points() for the moving camera's mosaic: each point's frames
  // first, then frame by frame (rows read in order), then sample() for the
  // points one of whose frames was not free.
  std::size_t sample_mosaic_points(std::span<const Point> points, std::uint8_t* values, std::uint8_t* found,
                                   int threads);
  // The moving camera's mosaic: the blocked runs per scene point, in frame
  // 0's coordinates (to_reference), over the frames' union.
  void build_mosaic(const CameraMotion& motion);
  // The mosaic index of (x, y) of the frame; false outside it or without one.
  [[nodiscard]] bool mosaic_index(int x, int y, std::size_t& index) const;
  // Where (x, y) of the frame lies in frame j (qx, qy); false when outside
  // frame j or not free there.
  bool free_at(int j, int x, int y, double& qx, double& qy) const;
  // Frame j's value at (qx, qy): the whole pixel where frame j is a
  // whole-pixel shift away, else linear.
  void read_at(int j, double qx, double qy, std::uint8_t* out) const;
  // Per channel, the samples found so far.
  using Samples = std::array<std::array<std::uint8_t, kMostSamples>, kMostChannels>;
  // Frame j's sample of (x, y) appended to `samples` (found grows) where the
  // point is in frame j and free there; false otherwise.
  bool take_free(int j, int x, int y, Samples& samples, int& found) const;

  // Each pixel's (fixed camera) or scene point's (moving camera's mosaic)
  // first and last blocked frame (-1: none), and 1 where the blocked frames
  // are one run; empty when neither applies.
  std::vector<int> first_blocked_;
  std::vector<int> last_blocked_;
  std::vector<std::uint8_t> one_run_;
  // The moving camera's mosaic: bit i set where the point is blocked at
  // its first blocked frame + i; 0 where its blocked frames span more than
  // kBitsFrames (those points visit their frames one by one).
  static constexpr int kBitsFrames = 64;
  std::vector<std::uint64_t> run_bits_;
  int mosaic_x0_ = 0;  // the moving camera's mosaic: its top left in reference pixels, and size
  int mosaic_y0_ = 0;
  int mosaic_w_ = 0;
  int mosaic_h_ = 0;
  Homography to_reference_{};           // the frame's (begin_frame) to the mosaic's coordinates
  std::vector<std::uint8_t> gathered_;  // sample_points' scratch: kMostSamples x channels per point
  std::vector<std::uint8_t> counts_;
  std::vector<std::uint32_t> pending_;
  // sample_mosaic_points' scratch, samples_ slots per point: each slot's
  // frame, whether it was free there, its value; the slots frame by frame.
  std::vector<int> frames_of_;
  std::vector<std::uint8_t> taken_;
  std::vector<std::uint8_t> read_;
  std::vector<std::uint32_t> order_;
  std::vector<std::uint32_t> per_frame_;  // per thread: where each frame's slots of its chunk start
};

}  // namespace stfx
