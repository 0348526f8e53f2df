// A camera's global motion through a clip (issue 18: a panning camera's
// clean plate and segmentation): per frame, the homography from its pixels
// to frame 0's, so that the same scene point can be found in every frame.
//
// Estimated with OpenCV (segment/camera_motion.cpp): ORB features of
// consecutive frames, matched (Hamming, Lowe's ratio test), give a coarse
// homography by RANSAC; a keyframe's corners tracked from there with
// pyramidal Lucas-Kanade refine it to a fraction of a pixel; the steps are
// chained to frame 0. Where an object's mask is known its pixels give no
// features (it moves on its own). A camera whose every frame
// maps within `fixed_tolerance` pixels of itself is fixed: the identity
// everywhere, exactly (no resampling blur).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/result.h"
#include "stv/volume.h"

namespace stfx {

// A 3x3 homography, row-major, mapping (x, y, 1) to (X, Y, W): (X/W, Y/W).
using Homography = std::array<double, 9>;

Homography identity_homography();
Homography multiply(const Homography& a, const Homography& b);  // a after b
Homography inverse(const Homography& h);                        // identity when singular

// Where h takes the point (x, y).
struct MappedPoint {
  double x;
  double y;
};
inline MappedPoint map_point(const Homography& h, double x, double y) {
  const double w = h[6] * x + h[7] * y + h[8];
  return {(h[0] * x + h[1] * y + h[2]) / w, (h[3] * x + h[4] * y + h[5]) / w};
}

// The 2x2 pixels and weights of linear sampling at (x, y), inside a
// width x height frame (the point clamped to its last pixel pair).
struct LinearTaps {
  int x0;
  int y0;
  int x1;
  int y1;
  double fx;
  double fy;
};
inline LinearTaps linear_taps(double x, double y, int width, int height) {
  const int x0 = std::min(static_cast<int>(x), std::max(0, width - 2));
  const int y0 = std::min(static_cast<int>(y), std::max(0, height - 2));
  return {x0, y0, std::min(x0 + 1, width - 1), std::min(y0 + 1, height - 1), x - x0, y - y0};
}

// The whole-pixel shift h amounts to, when it moves every corner of a
// width x height frame within `tolerance` pixels of one: copies and plates
// then read whole pixels (resampling by a few hundredths of a pixel would
// only blur them).
struct PixelShift {
  int dx = 0;
  int dy = 0;
};
std::optional<PixelShift> whole_pixel_shift(const Homography& h, int width, int height, double tolerance = 0.125);

struct CameraMotion {
  std::vector<Homography> to_reference;  // per frame; empty: a fixed camera

  [[nodiscard]] bool fixed() const { return to_reference.empty(); }
  // The homography taking frame `from`'s pixels to frame `to`'s.
  [[nodiscard]] Homography between(int from, int to) const;
  // The same motion in a plane sx, sy times the size (a YUV clip's chroma).
  [[nodiscard]] CameraMotion scaled(double sx, double sy) const;
};

struct CameraMotionOptions {
  int features = 1500;           // ORB features per frame
  double fixed_tolerance = 0.5;  // pixels: within this everywhere, the camera is fixed
  int threads = 1;
};

// `mask`: empty, or one byte per pixel per frame (>= 128: a moving object,
// left out of the matching). Fails (BadInput, naming `what` and the frame)
// where two consecutive frames share too few features to be matched: a cut,
// a blank frame, or more motion than the method follows.
Result<CameraMotion> estimate_camera_motion(const VolumeView& volume, std::span<const std::uint8_t> mask,
                                            const CameraMotionOptions& options, const std::string& what);

// True when a tenth of frame 0's corners (goodFeaturesToTrack, off the
// mask; at least 12) stay within `tolerance` pixels, tracked by
// Lucas-Kanade, in 9 of 10 of 40 frames spread over the clip: people
// passing hide or drag many corners, a moving camera moves all of them.
bool camera_looks_fixed(const VolumeView& volume, std::span<const std::uint8_t> mask, double tolerance = 1.0);

// What the camera is taken to do: Auto is fixed when it looks fixed, else
// estimated, and fixed again when it moves under fixed_tolerance or its
// frames cannot be matched (a blank wall has no features to follow);
// Moving estimates it and fails there.
enum class CameraKind { Auto, Fixed, Moving };

Result<CameraMotion> camera_motion_for(CameraKind kind, const VolumeView& volume, std::span<const std::uint8_t> mask,
                                       int threads, const std::string& what);

}  // namespace stfx
