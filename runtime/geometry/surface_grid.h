// The sampling positions of whole output frames: a surface evaluated at the
// pixel centres of a W x H output, once per surface change, into a grid
// allocated once (the resampler reads it: sampling/surface_resampler.h).
// Positions are held in 16.16 fixed point (1/65536 voxel, finer than the
// 1/16384 of the linear kernels' weights), so the kernels read 12 bytes a
// pixel, the same for every kind.
//
// Ownership: a PreparedSurface borrows its Surface, which must outlive it and
// may change between row() calls (a live surface's control points); a
// SurfacePath owns its key surfaces.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "core/result.h"
#include "geometry/plane.h"
#include "geometry/surface.h"

namespace stfx {

inline constexpr int kGridFractionBits = 16;
inline constexpr double kGridOne = 65536.0;
inline constexpr std::int32_t kNoPoint = INT32_MIN;  // in x: the pixel is background
// Points beyond this (in voxels) are background: no volume is that large
// (the resampler refuses volumes with an axis longer than this).
inline constexpr double kGridLimit = 32767.0;

struct SurfaceGrid {
  int width = 0;
  int height = 0;
  std::vector<std::int32_t> x, y, t;  // row-major, width x height

  void allocate(int w, int h);
  [[nodiscard]] std::size_t index(int i, int j) const { return static_cast<std::size_t>(j) * width + i; }
  // Point (i, j) in voxels, or nothing where the pixel is background.
  [[nodiscard]] std::optional<glm::dvec3> point(int i, int j) const;
};

// Where a frame's points go before the grid holds them: per axis p' = a p + b
// (an affine map: planes stay planes). The identity for a clip's
// full-resolution component; a subsampled component's voxels (4:2:0 chroma:
// 2, 2) as subsampled_plane() maps planes, luma position p to ((p.x - (sx -
// 1) / 2) / sx, (p.y - (sy - 1) / 2) / sy, p.t); a live buffer's: ages to
// its t, a surface written for another frame size to its own.
struct PointMap {
  glm::dvec3 scale{1.0, 1.0, 1.0};
  glm::dvec3 shift{0.0, 0.0, 0.0};

  static PointMap component(int sx, int sy);
  [[nodiscard]] glm::dvec3 operator()(const glm::dvec3& p) const { return p * scale + shift; }
  [[nodiscard]] Plane operator()(const Plane& plane) const;
};

// A surface made ready for grids of one size: a spline's basis functions per
// column and per row, a heightfield's map or expression at every pixel, a
// mesh's triangles rasterised into a coverage map.
class PreparedSurface {
 public:
  // Pixel (i, j) of the grid is at u = (i + 0.5) du, v = (j + 0.5) dv (0: 1 /
  // width, 1 / height).
  static Result<PreparedSurface> prepare(const Surface& surface, const VolumeExtent& extent, int width, int height,
                                         double du = 0.0, double dv = 0.0);

  // Row j's `width` points into `out`, `has[i]` 1 where the surface has one.
  void row(int j, glm::dvec3* out, std::uint8_t* has) const;
  // Bezier and nurbs only: row j's points through `map`, rounded into the
  // grid's row (x, y, t of `width` pixels), in one pass vectorised across
  // pixels (geometry/spline_rows.h: a live surface's every frame). The
  // same numbers on every CPU; against row() then fill() a grid number may
  // differ by one unit (the map and the rounding are folded together).
  void spline_row_to_grid(int j, const PointMap& map, std::int32_t* x, std::int32_t* y, std::int32_t* t) const;
  [[nodiscard]] bool is_spline() const { return !span_runs_.empty(); }

  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] double du() const { return du_; }
  [[nodiscard]] double dv() const { return dv_; }

 private:
  const Surface* surface_ = nullptr;
  VolumeExtent extent_;
  int width_ = 0;
  int height_ = 0;
  double du_ = 0.0;
  double dv_ = 0.0;
  std::vector<double> field_;          // heightfield: m at each pixel
  std::vector<int> span_u_, span_v_;   // spline: the span of each column and row
  std::vector<double> basis_u_;        // (degree_u + 1) per column
  std::vector<double> basis_columns_;  // the same by basis function: (degree_u + 1) rows of `width`
  struct SpanRun {
    int from;  // pixels [from, to) lie in one knot span
    int to;
    int first;  // its first control point column
  };
  std::vector<SpanRun> span_runs_;
  std::vector<double> basis_v_;         // (degree_v + 1) per row
  std::vector<std::int32_t> triangle_;  // mesh: the triangle covering each pixel, -1 none
};

enum class Between { Warp, Parallel, Explicit };
inline constexpr std::array<EnumName<Between>, 3> kBetweens{
    {{Between::Warp, "warp"}, {Between::Parallel, "parallel"}, {Between::Explicit, "explicit"}}};

// The N surfaces of a render, from key surfaces (the front first, the back
// last, more between make the path piecewise):
//   warp      S_k = (1 - s) F + s B, s = k / (N - 1) along the path; a pixel
//             where either has no point is background, except in the first
//             and last frames, which are the front's and the back's own
//   parallel  the front moved along t, its mean t going from the front's to
//             the back's
//   explicit  one frame per key
// Slices not given: explicit gives one per key; warp and parallel one per
// frame of the keys' mean-t distance (at least 2).
class SurfacePath {
 public:
  static Result<SurfacePath> create(std::vector<Surface> keys, Between between, int slices, const VolumeExtent& extent);

  [[nodiscard]] int slices() const { return slices_; }
  [[nodiscard]] const std::vector<Surface>& keys() const { return keys_; }
  // For a live surface that moves: its numbers (control points, t_black and
  // t_white, coefficients, a plane's axes) may change between fills, not its
  // shape (kinds, net sizes, knots, degrees, maps, meshes).
  [[nodiscard]] std::vector<Surface>& mutable_keys() { return keys_; }
  [[nodiscard]] Between between() const { return between_; }

  struct FillOptions {
    PointMap map;               // into the sampled volume's coordinates
    double du = 0.0, dv = 0.0;  // pixel spacing in (u, v); 0: 1 / the grid's size
    bool detect_plane = false;
    int threads = 1;
  };
  // Frame k's points at the pixel centres of `grid` (allocated by the
  // caller: its size is the output's), (i + 0.5) du, (j + 0.5) dv, through
  // `map` (a 4:2:0 chroma output of a W x H frame: PointMap::component(2, 2)
  // and du = 2 / W, dv = 2 / H, as subsampled_plane() places chroma pixels).
  // Where the frame is exactly a plane (every point within 1e-6 voxel of
  // the plane through its corner pixels) and `detect_plane`, returns that
  // plane (mapped): planes take the plane kernels. Prepares the keys for a
  // grid on first use.
  Result<std::optional<Plane>> fill(int k, const FillOptions& options, SurfaceGrid& grid);

  // Frame k's point at (u, v) in full-resolution coordinates (views,
  // previews, tests), or nothing.
  [[nodiscard]] std::optional<glm::dvec3> point(int k, double u, double v) const;

 private:
  struct Placement {
    int segment;  // keys segment, segment + 1
    double s;     // 0 .. 1 between them
  };
  [[nodiscard]] Placement place(int k) const;
  Result<std::vector<PreparedSurface>*> prepared_for(int width, int height, double du, double dv);

  std::vector<Surface> keys_;
  Between between_ = Between::Warp;
  int slices_ = 0;
  VolumeExtent extent_;
  std::vector<double> mean_t_;  // per key
  struct Prepared {
    int width;
    int height;
    double du;
    double dv;
    std::vector<PreparedSurface> keys;
  };
  std::vector<Prepared> prepared_;
  std::vector<glm::dvec3> scratch_;  // two rows of points per thread
  std::vector<std::uint8_t> scratch_has_;
};

}  // namespace stfx
