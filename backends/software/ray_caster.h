// The software backend's volume view (runtime/view/view.h): a CPU ray caster.
// Rays (one per pixel, square tiles of pixels spread over threads; on CPUs
// with AVX2 a clone of the march built for it, the same image bit for bit)
// are clipped to the volume's box and sampled trilinearly at `step` voxels,
// at parameters anchored on the voxel grid so that the default camera
// samples exactly at voxel centres.
// Composite runs front to back and stops at alpha >= 0.99; MIP / MinIP keep
// the maximum / minimum; Iso stops at the first sample with luminance >= iso
// and shades it (central-difference gradient, Lambert + Phong, headlight).
// Empty-space skipping (never changes the image, only the time): bricks of
// 16^3 cells and cubes of up to 7^3 bricks around each carry luminance ranges
// (built once per volume). An orthographic ray starts and stops at the depth
// range of the bricks that matter and may cover its pixel (ray_bricks.h,
// ContentDepth). The march jumps a cube whose range the mode skips exactly,
// to its first sample outside; through the rest it runs four samples at a
// time with no test, to about where a cube holding nothing worth a jump ends
// (visiting samples that could have been skipped changes nothing). Fours
// whose voxels cannot change the pixel (composite: no opacity; MIP / MinIP:
// cannot beat the extremum so far) are not blended.
#pragma once

#include <cstdint>
#include <vector>

#include "core/result.h"
#include "stv/frame.h"
#include "stv/volume.h"
#include "view/view.h"

namespace stfx {

// Luminance range of each brick: brick (bx, by, bt) bounds every trilinear
// sample whose cell starts in [16 bx, 16 bx + 15] x ... (voxels 16 bx ..
// 16 bx + 16, clamped to the volume).
class BrickMap {
 public:
  static constexpr int kShift = 4;  // bricks of 16^3 cells
  static constexpr int kSize = 1 << kShift;

  BrickMap() = default;
  // `threads` 0: all cores. `volume` in row order, as render() requires.
  BrickMap(const VolumeView& volume, int threads);

  [[nodiscard]] int count_x() const { return nx_; }
  [[nodiscard]] int count_y() const { return ny_; }
  [[nodiscard]] int count_t() const { return nt_; }
  [[nodiscard]] std::size_t size() const { return min_.size(); }
  [[nodiscard]] int index(int x0, int y0, int t0) const {
    return ((t0 >> kShift) * ny_ + (y0 >> kShift)) * nx_ + (x0 >> kShift);
  }
  [[nodiscard]] int index(const int (&column)[3]) const { return (column[2] * ny_ + column[1]) * nx_ + column[0]; }
  [[nodiscard]] float min(int brick) const { return min_[static_cast<std::size_t>(brick)]; }
  [[nodiscard]] float max(int brick) const { return max_[static_cast<std::size_t>(brick)]; }

  // Cubes of bricks: the bricks within r of a brick on every axis (clipped
  // to the map), r = 1 .. kCubeRadii, and the luminance range of them all,
  // so that empty space is left in jumps of up to 7 bricks.
  static constexpr int kCubeRadii = 3;
  [[nodiscard]] float cube_min(int r, int brick) const {
    return cube_min_[static_cast<std::size_t>(r - 1)][static_cast<std::size_t>(brick)];
  }
  [[nodiscard]] float cube_max(int r, int brick) const {
    return cube_max_[static_cast<std::size_t>(r - 1)][static_cast<std::size_t>(brick)];
  }

  // The minimum (or, `take_max`, maximum) of `values` (one a brick) over the
  // cube of radius r around each brick.
  [[nodiscard]] std::vector<float> cube_filter(const std::vector<float>& values, int r, bool take_max) const;

  // Per brick, the chessboard distance (in bricks, at most `cap`) to the
  // nearest brick `marked` (one a brick, non-zero: marked).
  [[nodiscard]] std::vector<int> chessboard_distance(const std::vector<std::uint8_t>& marked, int cap) const;

 private:
  int nx_ = 0;
  int ny_ = 0;
  int nt_ = 0;
  std::vector<float> min_;
  std::vector<float> max_;
  std::vector<float> cube_min_[kCubeRadii];
  std::vector<float> cube_max_[kCubeRadii];
};

// Views of one volume; the brick map is built once, here. The volume is
// borrowed: it must outlive the viewer and not change. Volumes in row order
// only (VoxelOrder::Rows); a Strips view is refused by render().
class SoftwareVolumeViewer {
 public:
  explicit SoftwareVolumeViewer(const VolumeView& volume, int threads = 0);

  // Renders into `out` (allocated here: settings' size, 3 channels).
  Result<void> render(const ViewSettings& settings, Image& out) const;

 private:
  VolumeView volume_;
  BrickMap bricks_;
};

// One view (builds the brick map when settings.skip_empty).
Result<void> render_view(const VolumeView& volume, const ViewSettings& settings, Image& out);

}  // namespace stfx
