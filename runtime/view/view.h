// Volume views: the STV seen as a volume (ray casting) to show its
// spatio-temporal objects and where sampling planes cut them. This header is
// the shared meaning of a view on every backend (no GL here).
//
// Coordinates are the voxel index space of geometry/plane.h: voxel (x, y, t)
// has its centre at integer coordinates, the volume spans [-0.5, dim-0.5].
//
// The camera contract:
//   - The default camera (azimuth 0, elevation 0, zoom 1, orthographic) looks
//     along +t at the x-y plane, x to the right and y down as in the frames.
//     Pixel spacing is max(W / width, H / height) / zoom voxels, centred on
//     the volume's centre, so at the frame size (width W, height H) the x-y
//     extent exactly fills the view and pixel (i, j) looks down the column of
//     voxels (i, j, *): rays of the default camera sample exactly at voxel
//     centres, and the default MIP is the per-pixel maximum over the frames.
//   - Azimuth (degrees) rotates the camera about the y axis: at +90 it looks
//     along +x with -t to the right (late frames appear on the left of the
//     view). Elevation (degrees) rotates about x, raising the camera above
//     the frames (towards -y): at +90 it looks along +y (down the frame), x
//     still to the right and +t at the top of the view. The rotation is
//     Ry(azimuth) * Rx(elevation). Zoom scales the image about its centre.
//   - Perspective: a pinhole camera on the view axis at distance
//     kPerspectiveDistance * diagonal from the volume's centre, its image
//     plane scaled so the plane through the volume's centre is framed exactly
//     as the orthographic view frames it.
//
// Output: always RGB (3 channels). Without `color` every mode works on the
// luminance of a voxel (grey volumes: the value; RGB: 0.299 R + 0.587 G +
// 0.114 B, unrounded) and writes it to all three channels; with `color` (RGB
// volumes) MIP and MinIP take the maximum / minimum per channel over the
// samples that pass the thresholds, composite and iso take colour from the
// voxels and opacity / the surface from luminance. Thresholds always test
// the luminance of a sample (Iso: whether a sample is a hit; the shading's
// gradient reads the unthresholded neighbourhood).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "core/result.h"
#include "geometry/plane.h"
#include "stv/frame.h"

namespace stfx {

struct Camera {
  double azimuth = 0;    // degrees about y
  double elevation = 0;  // degrees about x
  double zoom = 1;
  bool perspective = false;
};

enum class ViewMode { Composite, Mip, MinIp, Iso };

Result<ViewMode> parse_view_mode(const std::string& text);
const char* to_string(ViewMode mode);

// Composite: opacity and colour as ramps of luminance L (0..255).
//   opacity(L) = 0 below opacity_low, rising linearly to opacity_max at
//   opacity_high and above (per voxel of path: corrected for the step);
//   colour(L) = color_low + (color_high - color_low) * L / 255 (grey volumes
//   or without `color`; with `color` the voxel's own RGB).
struct TransferFunction {
  double opacity_low = 16;
  double opacity_high = 255;
  double opacity_max = 0.08;
  std::array<double, 3> color_low{0, 0, 0};
  std::array<double, 3> color_high{255, 255, 255};
};

// A line to draw in the view, in volume coordinates.
struct ViewSegment {
  glm::dvec3 a{0};
  glm::dvec3 b{0};
  std::array<std::uint8_t, 3> colour{255, 255, 255};
};

struct ViewSettings {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

  ViewMode mode = ViewMode::Composite;
  Camera camera;
  int width = 0;   // 0: the volume's frame width
  int height = 0;  // 0: the volume's frame height
  // A sample is ignored (no opacity, not a maximum, not a surface) when its
  // luminance is below threshold_min, above threshold_max, or (when
  // threshold_range is set) further than range_half_width from it. NaN: unset.
  double threshold_min = kUnset;
  double threshold_max = kUnset;
  double threshold_range = kUnset;
  double range_half_width = 5;  // the thesis's "range +-5"
  double iso = 128;             // Iso: the first sample with luminance >= iso
  bool color = false;           // RGB volumes: colour from the voxels
  TransferFunction transfer;
  std::array<std::uint8_t, 3> background{0, 0, 0};
  bool outline = false;       // the volume's bounding box drawn as lines
  std::vector<Plane> planes;  // each plane's quadrilateral, clipped to the box, drawn as lines
  int plane_width = 0;        // extent of a plane in output pixels (0: frame width)
  int plane_height = 0;       // (0: frame height)
  // More lines to draw, in volume coordinates (a surface's wireframe:
  // surface_wireframe()), clipped to the box like the planes.
  std::vector<ViewSegment> lines;
  double step = 1;         // sample distance along a ray, voxels
  int threads = 0;         // 0: all cores
  bool skip_empty = true;  // empty-space skipping (never changes the image)
};

// Checks ranges (sizes, step, zoom, thresholds); one-line bad_input errors.
Result<void> check_view_settings(const ViewSettings& settings);

// Luminance of one voxel of `channels` bytes (channels < 3: the first byte).
inline float voxel_luminance(const std::uint8_t* voxel, int channels) {
  if (channels < 3) return static_cast<float>(voxel[0]);
  return 0.299f * static_cast<float>(voxel[0]) + 0.587f * static_cast<float>(voxel[1]) +
         0.114f * static_cast<float>(voxel[2]);
}

// Whether a luminance passes the thresholds of `settings`.
struct ThresholdWindow {
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
  [[nodiscard]] bool contains(double value) const { return value >= low && value <= high; }
  [[nodiscard]] bool empty() const { return !(low <= high); }
};
ThresholdWindow threshold_window(const ViewSettings& settings);

inline constexpr double kPerspectiveDistance = 2.0;  // camera distance in volume diagonals

// Where the rays of a view go.
struct ViewGeometry {
  int width = 0;
  int height = 0;
  glm::dvec3 centre{0};   // of the volume
  glm::dvec3 right{0};    // image +x, unit
  glm::dvec3 down{0};     // image +y, unit
  glm::dvec3 forward{0};  // viewing direction, unit
  double spacing = 1;     // voxels per pixel on the plane through the centre
  bool perspective = false;
  glm::dvec3 eye{0};  // perspective only

  // The point of image position (px, py) (pixel i spans [i, i+1)) on the plane
  // through the centre.
  [[nodiscard]] glm::dvec3 screen_point(double px, double py) const {
    return centre + ((px - 0.5 * width) * spacing) * right + ((py - 0.5 * height) * spacing) * down;
  }
  // The ray through image position (px, py): origin and unit direction.
  void ray(double px, double py, glm::dvec3& origin, glm::dvec3& direction) const;
  // Image position of a volume point; false when it is not in front of the camera.
  bool project(const glm::dvec3& point, double& px, double& py) const;
};

ViewGeometry view_geometry(const Camera& camera, int volume_width, int volume_height, int volume_depth, int width,
                           int height);

// The 12 edges of the bounding box (when settings.outline), per plane the
// edges of its quadrilateral (origin + [0, plane_width] u + [0,
// plane_height] v) clipped to the box, in a colour per plane, and
// settings.lines clipped to the box.
std::vector<ViewSegment> view_segments(const ViewSettings& settings, int volume_width, int volume_height,
                                       int volume_depth);

// A surface as lines: `lines` + 1 curves of constant u and as many of
// constant v, each `steps` segments long, through `point(u, v)` (nothing
// where it has no point), in `colour`.
template <class PointAt>
void add_wireframe(PointAt point, int lines, int steps, const std::array<std::uint8_t, 3>& colour,
                   std::vector<ViewSegment>& out) {
  for (int family = 0; family < 2; ++family) {
    for (int l = 0; l <= lines; ++l) {
      const double fixed = static_cast<double>(l) / lines;
      std::optional<glm::dvec3> previous;
      for (int k = 0; k <= steps; ++k) {
        const double moving = static_cast<double>(k) / steps;
        const auto p = family == 0 ? point(fixed, moving) : point(moving, fixed);
        if (p && previous) out.push_back({*previous, *p, colour});
        previous = p;
      }
    }
  }
}

// The colour view_segments() gives plane k (and surface k of a view).
std::array<std::uint8_t, 3> overlay_colour(std::size_t k);

// Draws `segments` (projected through `geometry`) as one-pixel lines into the
// RGB image `out`: every backend draws its overlays with this, after its rays.
void draw_view_segments(const ViewGeometry& geometry, const std::vector<ViewSegment>& segments, Image& out);

}  // namespace stfx
