#include "segment/segment.h"

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <span>

#include <opencv2/imgproc.hpp>

#include "segment/camera_motion.h"
#include "segment/clean_plate.h"
#include "segment/local_plate.h"

namespace stfx {
namespace {

// Frame t's foreground against `plate` into `out` (CV_8U, 255 foreground).
void foreground(const VolumeView& volume, const Image& plate, int t, int threshold, cv::Mat& out) {
  const int channels = volume.channels;
  for (int y = 0; y < volume.height; ++y) {
    std::uint8_t* row = out.ptr<std::uint8_t>(y);
    const std::uint8_t* background = plate.row(y);
    for (int x = 0; x < volume.width; ++x) {
      const std::uint8_t* voxel = volume.frames[t] + volume.voxel_offset(x, y);
      int largest = 0;
      for (int c = 0; c < channels; ++c) {
        largest = std::max(largest, std::abs(voxel[c] - background[static_cast<std::size_t>(x) * channels + c]));
      }
      row[x] = largest > threshold ? 255 : 0;
    }
  }
  // On a copy grown by the frame's own edge pixels: OpenCV's default
  // borders would let the closing fill the gap between an object and the
  // frame's edge.
  static const cv::Mat open = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  static const cv::Mat close = cv::getStructuringElement(cv::MORPH_RECT, {5, 5});
  constexpr int kPad = 2;
  cv::Mat padded;
  cv::copyMakeBorder(out, padded, kPad, kPad, kPad, kPad, cv::BORDER_REPLICATE);
  cv::morphologyEx(padded, padded, cv::MORPH_OPEN, open);
  cv::morphologyEx(padded, padded, cv::MORPH_CLOSE, close);
  padded(cv::Rect(kPad, kPad, out.cols, out.rows)).copyTo(out);
}

// The labels of `labels` (count of them) that have a pixel where `reach`
// is set.
std::vector<std::uint8_t> labels_reached(const cv::Mat& labels, int count, const cv::Mat& reach) {
  std::vector<std::uint8_t> reached(static_cast<std::size_t>(count), 0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const std::uint8_t* r = reach.ptr<std::uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (r[x] != 0) reached[static_cast<std::size_t>(l[x])] = 1;
    }
  }
  reached[0] = 0;  // the background
  return reached;
}

// Fills the holes of `mask` (CV_8U, 0 or 255): background the frame's edge
// cannot reach. An object whose colours match the background in places
// would otherwise be pierced there, and an effect would show through it.
void fill_holes(cv::Mat& mask) {
  cv::Mat outside;
  cv::copyMakeBorder(mask, outside, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::floodFill(outside, cv::Point(0, 0), 128);
  for (int y = 0; y < mask.rows; ++y) {
    const std::uint8_t* o = outside.ptr<std::uint8_t>(y + 1) + 1;
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) m[x] = o[x] == 128 ? 0 : 255;
  }
}

// The labels `chosen` marks, as 255 in `mask`; how many were chosen.
int paint(const cv::Mat& labels, const std::vector<std::uint8_t>& chosen, cv::Mat& mask) {
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) m[x] = chosen[static_cast<std::size_t>(l[x])] != 0 ? 255 : 0;
  }
  return static_cast<int>(std::count_if(chosen.begin(), chosen.end(), [](std::uint8_t c) { return c != 0; }));
}

// The labels a seed touches (a box anywhere inside it).
void mark_seed(const Seed& seed, const cv::Mat& labels, std::vector<std::uint8_t>& marks) {
  for (int y = seed.y; y < seed.y + seed.height; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = seed.x; x < seed.x + seed.width; ++x) marks[static_cast<std::size_t>(row[x])] = 1;
  }
  marks[0] = 0;
}

// The plate frame t is compared with.
using PlateAt = std::function<const Image&(int t)>;

// One pass of steps 2 to 4 against the plates.
Result<void> link_tube(const VolumeView& volume, const PlateAt& plate_at, const std::vector<Seed>& seeds,
                       int seed_frame, const SegmentOptions& options, ObjectMask& result) {
  const int w = volume.width;
  const int h = volume.height;
  std::fill(result.voxels.begin(), result.voxels.end(), std::uint8_t{0});
  const auto mask_of = [&](int t) {
    return cv::Mat(h, w, CV_8U, result.voxels.data() + static_cast<std::size_t>(t) * w * h);
  };
  cv::Mat fg(h, w, CV_8U);
  cv::Mat labels;
  // Labels negative seeds at frame t touch: never part of the object.
  const auto strike_negatives = [&](int t, std::vector<std::uint8_t>& chosen) {
    std::vector<std::uint8_t> negative(chosen.size(), 0);
    for (const Seed& s : seeds) {
      if (!s.positive && s.frame == t) mark_seed(s, labels, negative);
    }
    for (std::size_t k = 0; k < chosen.size(); ++k) chosen[k] = negative[k] != 0 ? 0 : chosen[k];
  };
  foreground(volume, plate_at(seed_frame), seed_frame, options.threshold, fg);
  int count = cv::connectedComponents(fg, labels, 8, CV_32S);
  std::vector<std::uint8_t> chosen(static_cast<std::size_t>(count), 0);
  for (const Seed& seed : seeds) {
    if (!seed.positive) continue;
    std::vector<std::uint8_t> touched(chosen.size(), 0);
    mark_seed(seed, labels, touched);
    if (std::none_of(touched.begin(), touched.end(), [](std::uint8_t c) { return c != 0; })) {
      return bad_input(seed.option + ": touches nothing that moves: the frame matches the background there");
    }
    for (std::size_t k = 0; k < chosen.size(); ++k) chosen[k] |= touched[k];
  }
  strike_negatives(seed_frame, chosen);
  cv::Mat start = mask_of(seed_frame);
  paint(labels, chosen, start);
  fill_holes(start);
  result.first = result.last = seed_frame;
  const int r = options.link_radius;
  const cv::Mat grow = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1});
  cv::Mat reach;
  for (const int step : {1, -1}) {
    for (int t = seed_frame + step; t >= 0 && t < volume.depth; t += step) {
      cv::dilate(mask_of(t - step), reach, grow);
      foreground(volume, plate_at(t), t, options.threshold, fg);
      count = cv::connectedComponents(fg, labels, 8, CV_32S);
      chosen = labels_reached(labels, count, reach);
      strike_negatives(t, chosen);
      cv::Mat here = mask_of(t);
      if (paint(labels, chosen, here) == 0) break;  // occluded or gone: the tube ends
      fill_holes(here);
      if (step > 0) result.last = t;
      if (step < 0) result.first = t;
    }
  }
  return {};
}

// The mask grown by `margin` pixels, every frame (nonzero: not free).
void blocked_by(const ObjectMask& mask, int margin, std::vector<std::uint8_t>& out) {
  out.assign(mask.voxels.size(), 0);
  const cv::Mat grow = cv::getStructuringElement(cv::MORPH_RECT, {2 * margin + 1, 2 * margin + 1});
  const std::size_t pixels = static_cast<std::size_t>(mask.width) * mask.height;
  for (int t = 0; t < mask.depth; ++t) {
    const cv::Mat from(mask.height, mask.width, CV_8U, const_cast<std::uint8_t*>(mask.frame(t)));
    cv::Mat to(mask.height, mask.width, CV_8U, out.data() + pixels * t);
    cv::dilate(from, to, grow);
  }
}

}  // namespace

Result<ObjectMask> segment_object(const VolumeView& volume, const std::vector<Seed>& seeds,
                                  const SegmentOptions& options, MemoryBudget& budget) {
  STFX_TRY(check_seeds(seeds, {volume.width, volume.height, volume.depth}));
  int seed_frame = -1;
  for (const Seed& seed : seeds) {
    if (!seed.positive) continue;
    if (seed_frame >= 0 && seed.frame != seed_frame) {
      return bad_input(seed.option + ": the object's seeds must all be at one frame (" + std::to_string(seed_frame) +
                       " before)");
    }
    seed_frame = seed.frame;
  }
  const std::uint64_t bytes =
      static_cast<std::uint64_t>(volume.width) * static_cast<std::uint64_t>(volume.height) * volume.depth;
  STFX_TRY(budget.reserve(bytes, "the object mask"));
  ObjectMask result;
  result.width = volume.width;
  result.height = volume.height;
  result.depth = volume.depth;
  result.voxels.assign(bytes, 0);
  auto estimated = camera_motion_for(options.camera, volume, {}, options.threads, "the clip");
  if (!estimated) return estimated.error();
  const CameraMotion& motion = *estimated;
  Image plate;
  if (motion.fixed()) {
    const PlateAt same = [&](int) -> const Image& { return plate; };
    STFX_TRY(clean_plate(volume, {}, plate, options.threads));
    STFX_TRY(link_tube(volume, same, seeds, seed_frame, options, result));
    // Step 5: the plate without the object, then the tube again.
    STFX_TRY(clean_plate(volume, result.voxels, plate, options.threads));
    STFX_TRY(link_tube(volume, same, seeds, seed_frame, options, result));
    return result;
  }
  // A moving camera: a plate per frame, first from every other frame of a
  // wide window, then from the frames the first mask leaves free.
  result.camera_moved = true;
  plate.allocate({volume.width, volume.height, volume.channels});
  STFX_TRY(budget.reserve(bytes, "the object mask's margin"));
  std::vector<std::uint8_t> blocked;
  {
    PlateSampler first(volume, {}, motion, 15, 2);
    const PlateAt sampled = [&](int t) -> const Image& {
      first.begin_frame(t);
      first.fill(plate.pixels.data(), options.threads);
      return plate;
    };
    STFX_TRY(link_tube(volume, sampled, seeds, seed_frame, options, result));
  }
  blocked_by(result, 2, blocked);
  PlateSampler second(volume, blocked, motion, 7, 1);
  const PlateAt sampled = [&](int t) -> const Image& {
    second.begin_frame(t);
    second.fill(plate.pixels.data(), options.threads);
    return plate;
  };
  STFX_TRY(link_tube(volume, sampled, seeds, seed_frame, options, result));
  return result;
}

}  // namespace stfx
