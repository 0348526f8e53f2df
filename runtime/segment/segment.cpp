#include "segment/segment.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <span>

#include <opencv2/imgproc.hpp>

#include "segment/camera_motion.h"
#include "segment/clean_plate.h"
#include "segment/frame_mats.h"
#include "segment/local_plate.h"

namespace stfx {
namespace {

// Frame t's exposure against the plate's: the median of their ratio over
// pixels the plate shows bright enough (an automatic exposure or a cloud
// scales the whole frame; moving objects are too few to move the median).
float exposure_gain(const VolumeView& volume, const Image& plate, int t) {
  constexpr int kBins = 256;  // log2 ratios from 1/4 to 4
  std::array<int, kBins> counts{};
  int total = 0;
  const int channels = volume.channels;
  for (int y = 0; y < volume.height; y += 2) {
    const std::uint8_t* background = plate.row(y);
    for (int x = 0; x < volume.width; x += 2) {
      const std::uint8_t* voxel = volume.frames[t] + volume.voxel_offset(x, y);
      for (int c = 0; c < channels; ++c) {
        const int p = background[static_cast<std::size_t>(x) * channels + c];
        if (p < 16 || p > 240) continue;
        const double ratio = std::log2((voxel[c] + 0.5) / (p + 0.5));
        const int bin = std::clamp(static_cast<int>((ratio + 2.0) / 4.0 * kBins), 0, kBins - 1);
        ++counts[static_cast<std::size_t>(bin)];
        ++total;
      }
    }
  }
  if (total < 100) return 1.0F;
  int seen = 0;
  for (int bin = 0; bin < kBins; ++bin) {
    seen += counts[static_cast<std::size_t>(bin)];
    if (2 * seen >= total) return static_cast<float>(std::exp2((bin + 0.5) / kBins * 4.0 - 2.0));
  }
  return 1.0F;
}

// A colour pixel that is the plate darkened evenly in every channel (the
// ratios within kShadowSpread of each other, all in the shadow's range) and
// adds no texture of its own (its local deviation at most the plate's
// scaled by that ratio, plus kShadowGrain) is a cast shadow, not an object:
// the chromaticity test of shadow detectors, with a texture test that keeps
// a knitted grey jumper in front of a white wall. The same test with the
// plate lightened evenly (kLightFaintest..kLightBrightest) takes the light
// an object throws on a wall or floor (a pale cardigan in a sunlit room).
// A shadow's lightest channel may keep 99 %: the faint, warm shadow a
// person throws on a white wall as she walks out (0.97, 0.91, 0.84 of the
// plate in one-by-one-person-detection.mp4) carried the tube on after her.
constexpr float kShadowDarkest = 0.3F;
constexpr float kShadowLightest = 0.99F;
constexpr float kLightFaintest = 1.05F;
constexpr float kLightBrightest = 1.8F;
constexpr float kShadowSpread = 0.15F;
constexpr float kShadowGrain = 4.0F;

bool shadow(const std::uint8_t* voxel, const std::uint8_t* background, float gain, float deviation,
            float plate_deviation) {
  float lowest = 10;
  float highest = 0;
  for (int c = 0; c < 3; ++c) {
    const float ratio = (voxel[c] + 0.5F) / (gain * background[c] + 0.5F);
    lowest = std::min(lowest, ratio);
    highest = std::max(highest, ratio);
  }
  const bool darker = lowest >= kShadowDarkest && highest <= kShadowLightest;
  const bool lighter = lowest >= kLightFaintest && highest <= kLightBrightest;
  return (darker || lighter) && highest - lowest <= kShadowSpread &&
         deviation <= highest * gain * plate_deviation + kShadowGrain;
}

// The local standard deviation of an image's luma over 7x7 pixels (CV_32F).
void local_deviation(const cv::Mat& rows, int channels, cv::Mat& out) {
  cv::Mat luma;
  if (channels == 3) {
    cv::cvtColor(rows, luma, cv::COLOR_RGB2GRAY);
  } else {
    cv::cvtColor(rows, luma, cv::COLOR_RGBA2GRAY);
  }
  cv::Mat value;
  luma.convertTo(value, CV_32F);
  cv::Mat mean;
  cv::Mat square_mean;
  cv::boxFilter(value, mean, CV_32F, {7, 7});
  cv::boxFilter(value.mul(value), square_mean, CV_32F, {7, 7});
  cv::Mat variance = square_mean - mean.mul(mean);
  cv::max(variance, 0.0, variance);
  cv::sqrt(variance, out);
}

// Frame t's foreground against `plate` into `out` (CV_8U, 255 foreground):
// the largest channel difference from the plate, scaled to the frame's
// exposure, above the threshold; less shadows when asked.
void foreground(const VolumeView& volume, const Image& plate, int t, const SegmentOptions& options, cv::Mat& out) {
  const int channels = volume.channels;
  const float gain = exposure_gain(volume, plate, t);
  const auto threshold = static_cast<float>(options.threshold);
  const bool shadows = options.shadows_are_background && channels >= 3;
  cv::Mat deviation;
  cv::Mat plate_deviation;
  if (shadows) {
    cv::Mat rows;
    frame_rows(volume, t, rows);
    local_deviation(rows, channels, deviation);
    const cv::Mat plate_rows(volume.height, volume.width, CV_8UC(channels), const_cast<std::uint8_t*>(plate.row(0)));
    local_deviation(plate_rows, channels, plate_deviation);
  }
  for (int y = 0; y < volume.height; ++y) {
    std::uint8_t* row = out.ptr<std::uint8_t>(y);
    const std::uint8_t* background = plate.row(y);
    for (int x = 0; x < volume.width; ++x) {
      const std::uint8_t* voxel = volume.frames[t] + volume.voxel_offset(x, y);
      const std::uint8_t* under = background + static_cast<std::size_t>(x) * channels;
      float largest = 0;
      for (int c = 0; c < channels; ++c) largest = std::max(largest, std::abs(voxel[c] - gain * under[c]));
      bool moved = largest > threshold;
      if (moved && shadows) {
        moved = !shadow(voxel, under, gain, deviation.at<float>(y, x), plate_deviation.at<float>(y, x));
      }
      row[x] = moved ? 255 : 0;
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

// Unchooses specks: chosen components under a fiftieth of the largest
// chosen one (and under 64 pixels at most). Compression noise leaves
// specks beside an object; its growing reach would take them in.
void drop_specks(const cv::Mat& stats, std::vector<std::uint8_t>& chosen) {
  int largest = 0;
  for (std::size_t k = 1; k < chosen.size(); ++k) {
    if (chosen[k] != 0) largest = std::max(largest, stats.at<int>(static_cast<int>(k), cv::CC_STAT_AREA));
  }
  const int smallest = std::min(64, largest / 50);
  for (std::size_t k = 1; k < chosen.size(); ++k) {
    if (stats.at<int>(static_cast<int>(k), cv::CC_STAT_AREA) < smallest) chosen[k] = 0;
  }
}

// Unchooses components whose box lies more than kDetached pixels from the
// largest chosen one's box. A change the object caused once (a highlight on
// a table top as it passed) stays in the difference after it has walked on,
// and the frame-to-frame reach would keep it in the tube for good; parts of
// the object split by a thin occluder stay within that distance.
constexpr int kDetached = 32;
void drop_detached(const cv::Mat& stats, std::vector<std::uint8_t>& chosen) {
  int largest = -1;
  for (std::size_t k = 1; k < chosen.size(); ++k) {
    if (chosen[k] == 0) continue;
    if (largest < 0 ||
        stats.at<int>(static_cast<int>(k), cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) {
      largest = static_cast<int>(k);
    }
  }
  if (largest < 0) return;
  const auto box_of = [&](int k) {
    return cv::Rect(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                    stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT));
  };
  const cv::Rect main = box_of(largest);
  const cv::Rect near(main.x - kDetached, main.y - kDetached, main.width + 2 * kDetached, main.height + 2 * kDetached);
  for (std::size_t k = 1; k < chosen.size(); ++k) {
    if (chosen[k] != 0 && (box_of(static_cast<int>(k)) & near).empty()) chosen[k] = 0;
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

constexpr int kMostShrink = 8;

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
  cv::Mat stats;
  cv::Mat centroids;
  // Labels negative seeds at frame t touch: never part of the object.
  const auto strike_negatives = [&](int t, std::vector<std::uint8_t>& chosen) {
    std::vector<std::uint8_t> negative(chosen.size(), 0);
    for (const Seed& s : seeds) {
      if (!s.positive && s.frame == t) mark_seed(s, labels, negative);
    }
    for (std::size_t k = 0; k < chosen.size(); ++k) chosen[k] = negative[k] != 0 ? 0 : chosen[k];
  };
  foreground(volume, plate_at(seed_frame), seed_frame, options, fg);
  int count = cv::connectedComponents(fg, labels, 8, CV_32S);
  std::vector<std::uint8_t> chosen(static_cast<std::size_t>(count), 0);
  for (const Seed& seed : seeds) {
    if (!seed.positive) continue;
    std::vector<std::uint8_t> touched(chosen.size(), 0);
    mark_seed(seed, labels, touched);
    if (std::none_of(touched.begin(), touched.end(), [](std::uint8_t c) { return c != 0; })) {
      return bad_input(seed.option +
                       ": touches nothing that moves: the frame matches the background there (an object that "
                       "stays still for most of the clip needs --plate-frames, frames without it)");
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
      foreground(volume, plate_at(t), t, options, fg);
      count = cv::connectedComponentsWithStats(fg, labels, stats, centroids, 8, CV_32S);
      chosen = labels_reached(labels, count, reach);
      drop_specks(stats, chosen);
      drop_detached(stats, chosen);
      strike_negatives(t, chosen);
      cv::Mat here = mask_of(t);
      if (paint(labels, chosen, here) == 0) break;  // occluded or gone: the tube ends
      fill_holes(here);
      // Under an eighth of the last frame's area in one step: what is left
      // is not the object (a speck or a change it left beside its place,
      // which would carry the tube on to whatever touches it next). An
      // object leaving the frame or hidden bit by bit shrinks slower.
      const int area = cv::countNonZero(here);
      if (area * kMostShrink < cv::countNonZero(mask_of(t - step))) {
        here.setTo(0);
        break;
      }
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

// Step 6, colour clips: each frame's mask refined by GrabCut (OpenCV) in
// the mask's box grown by kBand: the mask shrunk by kBand is the object for
// sure, the rest of the mask probably, the band round it probably not,
// beyond it surely not. The object's and the background's colour models
// then decide the band: a cast shadow or a glow the difference took in goes
// back to the background.
constexpr int kBand = 12;

void refine_edges(const VolumeView& volume, const SegmentOptions& options, ObjectMask& result) {
  if (volume.channels < 3 || result.first < 0) return;
  const int w = volume.width;
  const int h = volume.height;
  const cv::Mat shrink = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * kBand + 1, 2 * kBand + 1});
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(1, options.threads))
  for (int t = result.first; t <= result.last; ++t) {
    cv::Mat mask(h, w, CV_8U, result.voxels.data() + static_cast<std::size_t>(t) * w * h);
    const cv::Rect box = cv::boundingRect(mask);
    if (box.width < 4 * kBand || box.height < 4 * kBand) continue;  // too small to have a sure core
    const cv::Rect roi = (box + cv::Size(2 * kBand, 2 * kBand) - cv::Point(kBand, kBand)) & cv::Rect(0, 0, w, h);
    cv::Mat rows;
    frame_rows(volume, t, rows);
    cv::Mat image;
    if (volume.channels == 3) {
      cv::cvtColor(rows(roi), image, cv::COLOR_RGB2BGR);
    } else {
      cv::cvtColor(rows(roi), image, cv::COLOR_RGBA2BGR);
    }
    const cv::Mat object = mask(roi);
    cv::Mat core;
    cv::erode(object, core, shrink);
    cv::Mat near;
    cv::dilate(object, near, shrink);
    cv::Mat labels(roi.size(), CV_8U, cv::Scalar(cv::GC_BGD));
    labels.setTo(cv::GC_PR_BGD, near);
    labels.setTo(cv::GC_PR_FGD, object);
    labels.setTo(cv::GC_FGD, core);
    if (cv::countNonZero(core) == 0) continue;
    cv::Mat background_model;
    cv::Mat object_model;
    // GrabCut's k-means draws from the thread's RNG: seeded per frame, so
    // that the mask is the same whatever thread ran the frame before.
    cv::theRNG().state = 0x5e9d0000ULL + static_cast<std::uint64_t>(t);
    cv::grabCut(image, labels, cv::Rect(), background_model, object_model, 2, cv::GC_INIT_WITH_MASK);
    cv::Mat refined = (labels == cv::GC_FGD) | (labels == cv::GC_PR_FGD);
    fill_holes(refined);
    refined.copyTo(object);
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
  const bool plate_frames = options.plate_end > 0;
  if (plate_frames &&
      (options.plate_first < 0 || options.plate_first >= options.plate_end || options.plate_end > volume.depth)) {
    return bad_input("--plate-frames " + std::to_string(options.plate_first) + ":" + std::to_string(options.plate_end) +
                     ": must be frames of the clip's " + std::to_string(volume.depth) + " (0.." +
                     std::to_string(volume.depth - 1) + ")");
  }
  if (plate_frames && !motion.fixed()) {
    return bad_input("--plate-frames is for a fixed camera: this one moves (give --camera fixed if it does not)");
  }
  if (motion.fixed()) {
    const PlateAt same = [&](int) -> const Image& { return plate; };
    VolumeView plate_view = volume;
    if (plate_frames) {
      plate_view.frames += options.plate_first;
      plate_view.depth = options.plate_end - options.plate_first;
    }
    STFX_TRY(clean_plate(plate_view, {}, plate, options.threads));
    STFX_TRY(link_tube(volume, same, seeds, seed_frame, options, result));
    // Step 5: the plate without the object, then the tube again.
    STFX_TRY(clean_plate(volume, result.voxels, plate, options.threads));
    STFX_TRY(link_tube(volume, same, seeds, seed_frame, options, result));
    if (options.refine) refine_edges(volume, options, result);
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
  STFX_TRY(budget.reserve(PlateSampler::runs_bytes(volume, true), "the clean plate's runs"));
  PlateSampler second(volume, blocked, motion, 7, 1);
  const PlateAt sampled = [&](int t) -> const Image& {
    second.begin_frame(t);
    second.fill(plate.pixels.data(), options.threads);
    return plate;
  };
  STFX_TRY(link_tube(volume, sampled, seeds, seed_frame, options, result));
  if (options.refine) refine_edges(volume, options, result);
  return result;
}

}  // namespace stfx
