// What one software volume render shares between its threads and the ray
// caster's per-target march (ray_march.cpp): the settings, the view, the
// tables and the volume's grid, built once a render (ray_caster.cpp) and
// read-only while the tiles are cast. Internal to the software backend.
#pragma once

#include <cstdint>

#include <glm/vec3.hpp>

#include "software/ray_caster.h"
#include "software/ray_sampling.h"
#include "software/ray_tables.h"
#include "stv/frame.h"
#include "stv/volume.h"
#include "view/view.h"

namespace stfx::ray {

// `view`, `skip` (the brick map; null: no skipping) and the volume's frames are
// borrowed and must outlive the state; it is neither copied nor moved (its
// tables refer to its geometry).
struct CastState {
  CastState(const VolumeView& volume, const BrickMap* skip, const ViewSettings& view, int width, int height)
      : settings(view),
        bricks(skip),
        geometry(view_geometry(view.camera, volume.width, volume.height, volume.depth, width, height)),
        tables(view, skip, geometry, volume.channels),
        grid{volume.frames,
             volume.row_bytes,
             volume.channels,
             volume.width,
             volume.height,
             volume.depth,
             even_pitch(volume.frames, volume.row_bytes, volume.height, volume.depth)},
        lo(-0.5),
        hi(glm::dvec3(volume.width, volume.height, volume.depth) - 0.5),
        four_ok(volume.channels == 1 &&
                static_cast<std::uint64_t>(volume.row_bytes) * static_cast<std::uint64_t>(volume.height) <
                    (1ULL << 31)) {}
  CastState(const CastState&) = delete;
  CastState& operator=(const CastState&) = delete;

  const ViewSettings& settings;
  const BrickMap* bricks;
  ViewGeometry geometry;
  ViewTables tables;  // after geometry, which it reads
  Grid grid;
  glm::dvec3 lo;  // the box the rays are clipped to: voxel centres +- 0.5
  glm::dvec3 hi;
  bool four_ok;  // grey frames small enough for load_four's 32-bit offsets
};

// Pixels [i0, i1) x [j0, j1) of `out` (3 channels, the view's size), on
// the best Highway target this CPU runs (the same bytes on every target);
// `rgb`: the volume has 3 or 4 channels.
void cast_tile(const CastState& state, bool rgb, int i0, int i1, int j0, int j1, Image& out);

}  // namespace stfx::ray
