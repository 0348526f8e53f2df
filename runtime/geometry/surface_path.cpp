// SurfacePath (geometry/surface_grid.h): the frames between key surfaces.
#include <algorithm>
#include <cmath>

#include <glm/common.hpp>

#include "geometry/surface_grid.h"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace stfx {

namespace {

// The mean t of a surface over the pixel centres of a grid of the volume's
// frame size (where it has points; 0 where it has none).
Result<double> mean_t(const Surface& surface, const VolumeExtent& extent) {
  const int w = std::max(1, std::min(extent.width, 256));
  const int h = std::max(1, std::min(extent.height, 256));
  auto prepared = PreparedSurface::prepare(surface, extent, w, h);
  if (!prepared) return prepared.error();
  std::vector<glm::dvec3> row(static_cast<std::size_t>(w));
  std::vector<std::uint8_t> has(static_cast<std::size_t>(w));
  double sum = 0.0;
  std::size_t count = 0;
  for (int j = 0; j < h; ++j) {
    prepared->row(j, row.data(), has.data());
    for (int i = 0; i < w; ++i) {
      if (has[i] == 0) continue;
      sum += row[i].z;
      ++count;
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

// Components that are dyadic to 2^-20 once roundoff is removed come back
// exact (the plane a file wrote, evaluated back from a surface).
double snap(double value) {
  const double snapped = std::round(value * 1048576.0) / 1048576.0;
  return std::abs(snapped - value) < 1e-9 ? snapped : value;
}

// Rounded half up to 1/65536 voxel: floor(value * 65536 + 0.5), for
// |value| < kGridLimit, as a truncation corrected for negative numbers
// (std::floor is a sequence of bit operations on baseline x86-64).
std::int32_t to_grid(double value) {
  const double scaled = value * kGridOne + 0.5;  // exact: a power of two, then a half
  const auto truncated = static_cast<std::int32_t>(scaled);
  return truncated - (static_cast<double>(truncated) > scaled ? 1 : 0);
}

}  // namespace

Result<SurfacePath> SurfacePath::create(std::vector<Surface> keys, Between between, int slices,
                                        const VolumeExtent& extent) {
  if (keys.empty()) return bad_input("no surfaces");
  if (slices < 0) return bad_input("slices must be at least 1");
  SurfacePath path;
  path.keys_ = std::move(keys);
  path.between_ = between;
  path.extent_ = extent;
  const int count = static_cast<int>(path.keys_.size());
  if (between == Between::Explicit) {
    if (slices != 0 && slices != count) {
      return bad_input("between = \"explicit\" makes one frame per surface: " + std::to_string(count) +
                       " surfaces, but " + std::to_string(slices) + " slices asked for");
    }
    path.slices_ = count;
    return path;
  }
  if (count < 2 && between == Between::Warp) return bad_input("between = \"warp\" needs a front and a back surface");
  path.mean_t_.reserve(path.keys_.size());
  for (const Surface& key : path.keys_) {
    auto mean = mean_t(key, extent);
    if (!mean) return mean.error();
    path.mean_t_.push_back(*mean);
  }
  if (slices == 0) {
    double distance = 0.0;
    for (std::size_t k = 1; k < path.mean_t_.size(); ++k) distance += std::abs(path.mean_t_[k] - path.mean_t_[k - 1]);
    slices = std::max(2, static_cast<int>(std::lround(distance)) + 1);
    if (count == 1) return bad_input("one surface: give the number of slices");
  }
  path.slices_ = slices;
  return path;
}

SurfacePath::Placement SurfacePath::place(int k) const {
  const int count = static_cast<int>(keys_.size());
  if (between_ == Between::Explicit || count == 1) return {std::min(k, count - 1), 0.0};
  if (slices_ <= 1) return {0, 0.0};
  if (k >= slices_ - 1) return {count - 2, 1.0};
  const double position = static_cast<double>(k) * (count - 1) / (slices_ - 1);
  const int segment = std::min(static_cast<int>(position), count - 2);
  return {segment, position - segment};
}

Result<std::vector<PreparedSurface>*> SurfacePath::prepared_for(int width, int height, double du, double dv) {
  for (Prepared& p : prepared_) {
    if (p.width == width && p.height == height && p.du == du && p.dv == dv) return &p.keys;
  }
  Prepared p{width, height, du, dv, {}};
  for (const Surface& key : keys_) {
    auto prepared = PreparedSurface::prepare(key, extent_, width, height, du, dv);
    if (!prepared) return prepared.error();
    p.keys.push_back(std::move(*prepared));
  }
  prepared_.push_back(std::move(p));
  return &prepared_.back().keys;
}

std::optional<glm::dvec3> SurfacePath::point(int k, double u, double v) const {
  const Placement at = place(k);
  const auto a = evaluate(keys_[static_cast<std::size_t>(at.segment)], extent_, u, v);
  if (between_ == Between::Explicit || keys_.size() == 1) return a;
  if (between_ == Between::Parallel) {
    if (!a) return std::nullopt;
    const double shift =
        at.s * (mean_t_[static_cast<std::size_t>(at.segment) + 1] - mean_t_[static_cast<std::size_t>(at.segment)]);
    return *a + glm::dvec3(0.0, 0.0, shift);
  }
  const auto b = evaluate(keys_[static_cast<std::size_t>(at.segment) + 1], extent_, u, v);
  if (at.s == 0.0) return a;
  if (at.s == 1.0) return b;
  if (!a || !b) return std::nullopt;
  return (1.0 - at.s) * *a + at.s * *b;
}

Result<std::optional<Plane>> SurfacePath::fill(int k, const FillOptions& options, SurfaceGrid& grid) {
  const int width = grid.width;
  const int height = grid.height;
  if (width <= 0 || height <= 0) return internal_error("surface grid not allocated");
  const PointMap& map = options.map;
  const double du = options.du > 0.0 ? options.du : 1.0 / width;
  const double dv = options.dv > 0.0 ? options.dv : 1.0 / height;
  auto prepared = prepared_for(width, height, du, dv);
  if (!prepared) return prepared.error();
  const std::vector<PreparedSurface>& keys = **prepared;
  const Placement at = place(k);
  const PreparedSurface& a = keys[static_cast<std::size_t>(at.segment)];
  const bool single = between_ == Between::Explicit || keys.size() == 1 || (between_ == Between::Warp && at.s == 0.0);
  const bool back_only = !single && between_ == Between::Warp && at.s == 1.0;
  const PreparedSurface* b = single ? nullptr : &keys[static_cast<std::size_t>(at.segment) + 1];
  const double shift =
      between_ == Between::Parallel && !single
          ? at.s * (mean_t_[static_cast<std::size_t>(at.segment) + 1] - mean_t_[static_cast<std::size_t>(at.segment)])
          : 0.0;
  const double s = at.s;
  const int threads = std::max(1, options.threads);
  const std::size_t per_thread = 2 * static_cast<std::size_t>(width);
  if (scratch_.size() < per_thread * threads) {
    scratch_.resize(per_thread * threads);
    scratch_has_.resize(per_thread * threads);
  }

  // Row j's frame points (full-resolution coordinates) into the scratch of
  // thread `slot`; returns the points.
  const auto frame_row = [&](int j, int slot, const std::uint8_t*& has) -> const glm::dvec3* {
    glm::dvec3* pa = &scratch_[per_thread * slot];
    glm::dvec3* pb = pa + width;
    std::uint8_t* ha = &scratch_has_[per_thread * slot];
    std::uint8_t* hb = ha + width;
    has = ha;
    if (back_only) {
      b->row(j, pa, ha);
      return pa;
    }
    a.row(j, pa, ha);
    if (single) return pa;
    if (between_ == Between::Parallel) {
      for (int i = 0; i < width; ++i) pa[i].z += shift;
      return pa;
    }
    b->row(j, pb, hb);
    for (int i = 0; i < width; ++i) {
      ha[i] = ha[i] & hb[i];
      pa[i] = (1.0 - s) * pa[i] + s * pb[i];
    }
    return pa;
  };

  // The plane through the corner pixels' points, when asked for.
  std::optional<Plane> plane;
  if (options.detect_plane) {
    const std::uint8_t* has = nullptr;
    const glm::dvec3* top = frame_row(0, 0, has);
    if (has[0] != 0 && has[width - 1] != 0) {
      const glm::dvec3 p00 = top[0];
      const glm::dvec3 p10 = top[width - 1];
      const glm::dvec3* bottom = frame_row(height - 1, 0, has);
      if (has[0] != 0) {
        const glm::dvec3 p01 = bottom[0];
        const glm::dvec3 u = width > 1 ? (p10 - p00) / (width - 1.0) : glm::dvec3(0.0);
        const glm::dvec3 v = height > 1 ? (p01 - p00) / (height - 1.0) : glm::dvec3(0.0);
        const glm::dvec3 origin = p00 - 0.5 * u - 0.5 * v;
        const auto snapped = [](glm::dvec3 p) { return glm::dvec3(snap(p.x), snap(p.y), snap(p.z)); };
        plane = plane_from_axes(snapped(origin), snapped(u), snapped(v));
      }
    }
  }
  // A cheap look first: nine points inside the frame against the corners'
  // plane (most curved frames fail here, before any full pass).
  if (plane) {
    for (int gj = 1; gj <= 3 && plane; ++gj) {
      for (int gi = 1; gi <= 3 && plane; ++gi) {
        const int i = gi * (width - 1) / 4;
        const int j = gj * (height - 1) / 4;
        const auto p = point(k, (i + 0.5) * du, (j + 0.5) * dv);
        const glm::dvec3 d = p ? glm::abs(*p - sample_point(*plane, i, j)) : glm::dvec3(1.0);
        if (std::max({d.x, d.y, d.z}) > 1e-6) plane.reset();
      }
    }
  }
  // One spline alone: its rows straight into the grid, vectorised.
  const PreparedSurface* only = single ? &a : (back_only ? b : nullptr);
  if (!plane && only != nullptr && only->is_spline()) {
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (int j = 0; j < height; ++j) {
      const std::size_t base = grid.index(0, j);
      only->spline_row_to_grid(j, map, &grid.x[base], &grid.y[base], &grid.t[base]);
    }
    return std::optional<Plane>{};
  }
  int off_plane = 0;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1) reduction(+ : off_plane)
  for (int j = 0; j < height; ++j) {
    int slot = 0;
#if defined(_OPENMP)
    slot = omp_get_thread_num();
#endif
    const std::uint8_t* has = nullptr;
    const glm::dvec3* points = frame_row(j, slot, has);
    const std::size_t base = grid.index(0, j);
    for (int i = 0; i < width; ++i) {
      const glm::dvec3 p = points[i];
      const glm::dvec3 q = map(p);
      const bool inside =
          has[i] != 0 && std::abs(q.x) < kGridLimit && std::abs(q.y) < kGridLimit && std::abs(q.z) < kGridLimit;
      if (plane) {
        const glm::dvec3 expected = sample_point(*plane, i, j);
        const glm::dvec3 d = glm::abs(p - expected);
        if (has[i] == 0 || std::max({d.x, d.y, d.z}) > 1e-6) ++off_plane;
      }
      grid.x[base + i] = inside ? to_grid(q.x) : kNoPoint;
      grid.y[base + i] = inside ? to_grid(q.y) : 0;
      grid.t[base + i] = inside ? to_grid(q.z) : 0;
    }
  }
  if (plane && off_plane == 0) return std::optional<Plane>(map(*plane));
  return std::optional<Plane>{};
}

}  // namespace stfx
