// The software volume view: a render's shared state (ray_march.h) built
// once, its tiles spread over OpenMP threads and cast by the march
// (ray_march.cpp, on the best Highway target this CPU runs).
#include "software/ray_caster.h"
#include "software/ray_march.h"

#include <omp.h>

#include <algorithm>
#include <string>

namespace stfx {

namespace {

using ray::cast_tile;
using ray::CastState;

int thread_count(int requested) {
  return requested > 0 ? requested : std::max(1, omp_get_max_threads());
}

Result<void> render_impl(const VolumeView& volume, const BrickMap* bricks, const ViewSettings& settings, Image& out) {
  STFX_TRY(check_view_settings(settings));
  if (volume.width <= 0 || volume.height <= 0 || volume.depth <= 0 || volume.frames == nullptr) {
    return bad_input("volume view: the volume is empty");
  }
  if (volume.channels < 1 || volume.channels > 4) {
    return bad_input("volume view: volumes of 1 to 4 channels only (got " + std::to_string(volume.channels) + ")");
  }
  if (!volume.rows()) return internal_error("volume view: the ray caster reads volumes in row order");
  const int width = settings.width > 0 ? settings.width : volume.width;
  const int height = settings.height > 0 ? settings.height : volume.height;
  out.allocate({width, height, 3});
  const CastState state(volume, bricks, settings, width, height);
  const bool rgb = volume.channels >= 3;
  // Square tiles, not rows: a tile's rays share most of their voxels while
  // they are in cache (a row of rays sweeps a whole slab of the volume).
  constexpr int kTile = 16;
  const int tiles_x = (width + kTile - 1) / kTile;
  const int tiles = tiles_x * ((height + kTile - 1) / kTile);
#pragma omp parallel for schedule(dynamic, 1) num_threads(thread_count(settings.threads))
  for (int tile = 0; tile < tiles; ++tile) {
    const int i0 = tile % tiles_x * kTile;
    const int j0 = tile / tiles_x * kTile;
    const int i1 = std::min(i0 + kTile, width);
    const int j1 = std::min(j0 + kTile, height);
    cast_tile(state, rgb, i0, i1, j0, j1, out);
  }
  draw_view_segments(state.geometry, view_segments(settings, volume.width, volume.height, volume.depth), out);
  return {};
}

}  // namespace

SoftwareVolumeViewer::SoftwareVolumeViewer(const VolumeView& volume, int threads)
    : volume_(volume), bricks_(volume, threads) {}

Result<void> SoftwareVolumeViewer::render(const ViewSettings& settings, Image& out) const {
  return render_impl(volume_, settings.skip_empty ? &bricks_ : nullptr, settings, out);
}

Result<void> render_view(const VolumeView& volume, const ViewSettings& settings, Image& out) {
  if (!settings.skip_empty || volume.frames == nullptr || volume.depth <= 0) {
    return render_impl(volume, nullptr, settings, out);
  }
  const BrickMap bricks(volume, settings.threads);
  return render_impl(volume, &bricks, settings, out);
}

}  // namespace stfx
