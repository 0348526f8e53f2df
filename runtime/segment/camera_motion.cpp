#include "segment/camera_motion.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "segment/frame_mats.h"

namespace stfx {

Homography identity_homography() {
  return {1, 0, 0, 0, 1, 0, 0, 0, 1};
}

Homography multiply(const Homography& a, const Homography& b) {
  Homography out{};
  for (std::size_t r = 0; r < 3; ++r) {
    for (std::size_t c = 0; c < 3; ++c) {
      out[r * 3 + c] = a[r * 3] * b[c] + a[r * 3 + 1] * b[3 + c] + a[r * 3 + 2] * b[6 + c];
    }
  }
  return out;
}

Homography inverse(const Homography& h) {
  const double det =
      h[0] * (h[4] * h[8] - h[5] * h[7]) - h[1] * (h[3] * h[8] - h[5] * h[6]) + h[2] * (h[3] * h[7] - h[4] * h[6]);
  if (!std::isfinite(det) || std::abs(det) < 1e-12) return identity_homography();
  const double s = 1.0 / det;
  return {(h[4] * h[8] - h[5] * h[7]) * s, (h[2] * h[7] - h[1] * h[8]) * s, (h[1] * h[5] - h[2] * h[4]) * s,
          (h[5] * h[6] - h[3] * h[8]) * s, (h[0] * h[8] - h[2] * h[6]) * s, (h[2] * h[3] - h[0] * h[5]) * s,
          (h[3] * h[7] - h[4] * h[6]) * s, (h[1] * h[6] - h[0] * h[7]) * s, (h[0] * h[4] - h[1] * h[3]) * s};
}

Homography CameraMotion::between(int from, int to) const {
  if (fixed()) return identity_homography();
  return multiply(inverse(to_reference[static_cast<std::size_t>(to)]), to_reference[static_cast<std::size_t>(from)]);
}

std::optional<PixelShift> whole_pixel_shift(const Homography& h, int width, int height, double tolerance) {
  const MappedPoint origin = map_point(h, 0, 0);
  const PixelShift shift{static_cast<int>(std::lround(origin.x)), static_cast<int>(std::lround(origin.y))};
  for (const auto& [x, y] :
       {std::pair{0.0, 0.0}, {width - 1.0, 0.0}, {0.0, height - 1.0}, {width - 1.0, height - 1.0}}) {
    const MappedPoint m = map_point(h, x, y);
    if (!(std::abs(m.x - x - shift.dx) <= tolerance && std::abs(m.y - y - shift.dy) <= tolerance)) return std::nullopt;
  }
  return shift;
}

CameraMotion CameraMotion::scaled(double sx, double sy) const {
  CameraMotion out;
  const Homography scale{sx, 0, 0, 0, sy, 0, 0, 0, 1};
  const Homography unscale{1 / sx, 0, 0, 0, 1 / sy, 0, 0, 0, 1};
  for (const Homography& h : to_reference) out.to_reference.push_back(multiply(scale, multiply(h, unscale)));
  return out;
}

namespace {

struct Features {
  std::vector<cv::KeyPoint> points;
  cv::Mat descriptors;
};

// The largest distance any corner of a w x h frame moves under h.
double corner_shift(const Homography& h, int width, int height) {
  double largest = 0;
  for (const auto& [x, y] :
       {std::pair{0.0, 0.0}, {width - 1.0, 0.0}, {0.0, height - 1.0}, {width - 1.0, height - 1.0}}) {
    const MappedPoint m = map_point(h, x, y);
    largest = std::max(largest, std::hypot(m.x - x, m.y - y));
  }
  return largest;
}

}  // namespace

namespace {

constexpr std::size_t kFewest = 12;

Homography from_mat(const cv::Mat& h) {
  Homography out{};
  for (int k = 0; k < 9; ++k) out[static_cast<std::size_t>(k)] = h.at<double>(k / 3, k % 3);
  return out;
}

// Where features may be taken: not on the object (grown by 4 px); empty
// when there is no mask.
void allowed_at(std::span<const std::uint8_t> mask, const VolumeView& volume, int t, cv::Mat& allowed) {
  allowed.release();
  if (mask.empty()) return;
  const std::size_t pixels = static_cast<std::size_t>(volume.width) * volume.height;
  const cv::Mat object(volume.height, volume.width, CV_8U,
                       const_cast<std::uint8_t*>(mask.data() + pixels * static_cast<std::size_t>(t)));
  static const cv::Mat grow = cv::getStructuringElement(cv::MORPH_ELLIPSE, {9, 9});
  cv::dilate(object >= 128, allowed, grow);
  cv::bitwise_not(allowed, allowed);
}

// The coarse step from frame t to frame t - 1 from ORB matches; empty when
// too few agree.
cv::Mat orb_step(const Features& before, const Features& now) {
  std::vector<cv::Point2f> from;
  std::vector<cv::Point2f> to;
  if (!before.descriptors.empty() && !now.descriptors.empty()) {
    const cv::BFMatcher matcher(cv::NORM_HAMMING);
    std::vector<std::vector<cv::DMatch>> pairs;
    matcher.knnMatch(now.descriptors, before.descriptors, pairs, 2);
    for (const auto& pair : pairs) {
      if (pair.size() == 2 && pair[0].distance < 0.75F * pair[1].distance) {
        from.push_back(now.points[static_cast<std::size_t>(pair[0].queryIdx)].pt);
        to.push_back(before.points[static_cast<std::size_t>(pair[0].trainIdx)].pt);
      }
    }
  }
  if (from.size() < kFewest) return {};
  cv::Mat inliers;
  cv::Mat h = cv::findHomography(from, to, cv::RANSAC, 1.5, inliers, 4000, 0.999);
  if (h.empty() || static_cast<std::size_t>(cv::countNonZero(inliers)) < kFewest) return {};
  return h;
}

// The keyframe the later frames are tracked to (fewer steps chained, so
// less drift than frame to frame).
struct Keyframe {
  int frame = 0;
  cv::Mat grey;
  std::vector<cv::Point2f> points;
};

}  // namespace

// Two stages per frame t: ORB matches with frame t - 1 give a coarse step
// (large motion, no prior); then the keyframe's corners
// (goodFeaturesToTrack) are tracked into t with pyramidal Lucas-Kanade from
// where the coarse estimate puts them, to a fraction of a pixel, and the
// homography is fitted to them by RANSAC. A new keyframe is taken when
// fewer than half its corners still agree.
Result<CameraMotion> estimate_camera_motion(const VolumeView& volume, std::span<const std::uint8_t> mask,
                                            const CameraMotionOptions& options, const std::string& what) {
  const std::size_t frame_pixels = static_cast<std::size_t>(volume.width) * volume.height;
  if (!mask.empty() && mask.size() != frame_pixels * volume.depth) {
    return bad_input(what + ": the mask's size does not match the clip's");
  }
  std::vector<Features> features(static_cast<std::size_t>(volume.depth));
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(1, options.threads))
  for (int t = 0; t < volume.depth; ++t) {
    cv::Mat grey;
    frame_luma(volume, t, grey);
    cv::Mat allowed;
    allowed_at(mask, volume, t, allowed);
    // A FAST threshold of 10 (OpenCV's default 20 misses low-contrast scenes).
    const cv::Ptr<cv::ORB> orb = cv::ORB::create(options.features, 1.2F, 8, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31, 10);
    Features& f = features[static_cast<std::size_t>(t)];
    orb->detectAndCompute(grey, allowed, f.points, f.descriptors);
  }
  CameraMotion motion;
  motion.to_reference.assign(static_cast<std::size_t>(volume.depth), identity_homography());
  if (volume.depth == 0) return motion;
  Keyframe key;
  const auto take_keyframe = [&](int t, const cv::Mat& grey) {
    key.frame = t;
    key.grey = grey.clone();
    cv::Mat allowed;
    allowed_at(mask, volume, t, allowed);
    cv::goodFeaturesToTrack(key.grey, key.points, 800, 0.01, 6, allowed);
  };
  cv::Mat grey;
  frame_luma(volume, 0, grey);
  take_keyframe(0, grey);
  Homography to_key = identity_homography();  // frame t - 1 to the keyframe
  const cv::TermCriteria until(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 0.001);
  double largest = 0;
  for (int t = 1; t < volume.depth; ++t) {
    const cv::Mat step = orb_step(features[static_cast<std::size_t>(t) - 1], features[static_cast<std::size_t>(t)]);
    if (step.empty()) {
      return bad_input(what + ": frames " + std::to_string(t - 1) + " and " + std::to_string(t) +
                       " share too few features to follow the camera (a cut, a blank frame, or too fast a pan)");
    }
    Homography coarse = multiply(to_key, from_mat(step));  // frame t to the keyframe
    frame_luma(volume, t, grey);
    std::vector<cv::Point2f> tracked;
    const Homography from_key = inverse(coarse);
    for (const cv::Point2f& p : key.points) {
      const MappedPoint m = map_point(from_key, p.x, p.y);
      tracked.emplace_back(static_cast<float>(m.x), static_cast<float>(m.y));
    }
    std::vector<std::uint8_t> status;
    std::vector<float> error;
    std::size_t agreeing = 0;
    if (!key.points.empty()) {
      cv::calcOpticalFlowPyrLK(key.grey, grey, key.points, tracked, status, error, {21, 21}, 3, until,
                               cv::OPTFLOW_USE_INITIAL_FLOW);
      std::vector<cv::Point2f> from;
      std::vector<cv::Point2f> to;
      // Lucas-Kanade's window must lie inside the frame to be exact.
      constexpr float kInside = 11;
      const float right = static_cast<float>(volume.width - 1) - kInside;
      const float bottom = static_cast<float>(volume.height - 1) - kInside;
      const auto inside = [&](const cv::Point2f& p) {
        return p.x >= kInside && p.y >= kInside && p.x <= right && p.y <= bottom;
      };
      for (std::size_t i = 0; i < status.size(); ++i) {
        if (status[i] == 0 || !inside(tracked[i])) continue;
        from.push_back(tracked[i]);
        to.push_back(key.points[i]);
      }
      if (from.size() >= kFewest) {
        cv::Mat inliers;
        const cv::Mat fine = cv::findHomography(from, to, cv::RANSAC, 1.0, inliers, 4000, 0.999);
        agreeing = fine.empty() ? 0 : static_cast<std::size_t>(cv::countNonZero(inliers));
        if (agreeing >= kFewest) coarse = from_mat(fine);
      }
    }
    motion.to_reference[static_cast<std::size_t>(t)] =
        multiply(motion.to_reference[static_cast<std::size_t>(key.frame)], coarse);
    to_key = coarse;
    // A new keyframe once half its corners are lost (left the frame, or
    // hidden): far from its keyframe a frame's fit is less exact.
    if (agreeing * 2 < key.points.size() || agreeing < 4 * kFewest) {
      take_keyframe(t, grey);
      to_key = identity_homography();
    }
    largest =
        std::max(largest, corner_shift(motion.to_reference[static_cast<std::size_t>(t)], volume.width, volume.height));
  }
  if (largest <= options.fixed_tolerance) motion.to_reference.clear();
  return motion;
}

bool camera_looks_fixed(const VolumeView& volume, std::span<const std::uint8_t> mask, double tolerance) {
  if (volume.depth < 2) return true;
  cv::Mat first;
  frame_luma(volume, 0, first);
  cv::Mat allowed;
  allowed_at(mask, volume, 0, allowed);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(first, corners, 400, 0.01, 8, allowed);
  if (corners.size() < kFewest) return false;
  const cv::TermCriteria until(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  const int step = std::max(1, volume.depth / 40);
  int frames = 0;
  int still = 0;
  cv::Mat grey;
  for (int t = step; t < volume.depth; t += step) {
    frame_luma(volume, t, grey);
    std::vector<cv::Point2f> tracked = corners;
    std::vector<std::uint8_t> status;
    std::vector<float> error;
    cv::calcOpticalFlowPyrLK(first, grey, corners, tracked, status, error, {21, 21}, 2, until,
                             cv::OPTFLOW_USE_INITIAL_FLOW);
    // Still when a tenth of the corners stay: people passing hide or drag
    // many (a white room's corners are few, round its furniture), a moving
    // camera moves all of them.
    std::size_t stayed = 0;
    for (std::size_t i = 0; i < corners.size(); ++i) {
      stayed += status[i] != 0 && cv::norm(tracked[i] - corners[i]) <= tolerance ? 1 : 0;
    }
    ++frames;
    still += stayed >= std::max(kFewest, corners.size() / 10) ? 1 : 0;
  }
  return still * 10 >= frames * 9;
}

Result<CameraMotion> camera_motion_for(CameraKind kind, const VolumeView& volume, std::span<const std::uint8_t> mask,
                                       int threads, const std::string& what) {
  if (kind == CameraKind::Fixed) return CameraMotion{};
  if (kind == CameraKind::Auto && camera_looks_fixed(volume, mask)) return CameraMotion{};
  CameraMotionOptions options;
  options.threads = threads;
  if (kind == CameraKind::Moving) options.fixed_tolerance = -1;
  auto motion = estimate_camera_motion(volume, mask, options, what);
  if (!motion && kind == CameraKind::Auto) return CameraMotion{};
  return motion;
}

}  // namespace stfx
