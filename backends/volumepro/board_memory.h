// Inside the board model (not part of the device API): its memory, the
// classified run-length encodings of the volume, and the two engines that use
// them (encode.cpp: classification and encoding; shear_warp.cpp: the
// factorisation, compositing and the warp).
//
// The rolling volume is a ring of slots, one per slice along t. Runs never go
// along t, so a new frame touches W x H voxels of every encoding:
//   - runs along x (layout 0): the lines of a slot are its rows y; they serve
//     the principal axes t (slices t, rows y) and y (slices y, rows t);
//   - runs along y (layout 1): the lines of a slot are its columns x; they
//     serve the principal axis x (slices x, rows t).
// Each slot's lines are encoded on their own and remember what they were
// encoded from (a signature), so a render re-encodes exactly the slots whose
// voxels, neighbours (when gradients are used) or classification changed.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "volumepro/board.h"

namespace stfx::volumepro {

inline constexpr int kOpacityOne = 4095;                               // classified opacities are 12-bit
inline constexpr int kNormalSide = 64;                                 // octahedral normal grid: 64 x 64 directions
inline constexpr std::uint16_t kNoNormal = kNormalSide * kNormalSide;  // a zero gradient
inline constexpr int kNormalCodes = kNoNormal + 1;

// A classified voxel in a run.
struct Voxel {
  std::uint16_t opacity;         // 1..4095 (0 never appears in a run)
  std::uint16_t normal;          // octahedral code, kNoNormal without normals
  std::uint8_t r, g, b, unused;  // unused stays 0 (the decoder reads r, g, b, unused as one vector)
};
static_assert(sizeof(Voxel) == 8);

// A run of non-transparent voxels [start, start + length) of a line; its
// voxels are at `voxel` in the slot's voxel array. The gaps between runs are
// the transparent runs.
struct Span {
  std::uint16_t start;
  std::uint16_t length;
  std::uint32_t voxel;
};

struct LineRef {
  const Span* spans = nullptr;
  int count = 0;
  const Voxel* voxels = nullptr;
};

// The lines one slot contributes to one encoding.
struct SlotLines {
  std::vector<std::uint32_t> first;  // per line, its first span; one more at the end
  std::vector<Span> spans;
  std::vector<Voxel> voxels;
  std::array<std::uint64_t, 4> signature{};  // all zero: never encoded

  [[nodiscard]] LineRef line(int k) const {
    const std::uint32_t a = first[static_cast<std::size_t>(k)];
    const std::uint32_t b = first[static_cast<std::size_t>(k) + 1];
    return {spans.data() + a, static_cast<int>(b - a), voxels.data()};
  }
};

// A dense 8-bit field of one slot in one layout (MIP, MinIP).
struct Field {
  std::vector<std::uint8_t> data;
  std::uint64_t stamp = 0;  // the slot content it was made from
};

struct BoardMemory {
  // The caller's frames and how they map onto board voxels.
  PlaneLayout frame;
  int frames = 0;            // frames the caller's volume holds
  Extent factor{1, 1, 1};    // downsampling factors
  std::uint64_t pushed = 0;  // frames received

  int nx = 0;  // board voxels per slice
  int ny = 0;
  int channels = 1;
  int slots = 0;  // ring size
  int head = 0;   // slot of t = 0
  int count = 0;  // slices held

  std::size_t pitch = 0;          // bytes between raw slots
  std::vector<std::uint8_t> raw;  // slots x pitch (+ the sampling kernels' tail)
  std::vector<const std::uint8_t*> time_order;
  std::vector<std::uint64_t> stamp;  // per slot, its content (0: empty)
  std::uint64_t next_stamp = 1;
  std::vector<std::vector<std::uint8_t>> lum;  // per slot, luminance rounded, x fastest
  std::vector<std::uint32_t> sum;              // temporal downsampling: the newest group's sums
  int group_frames = 0;                        // frames in the newest group

  std::array<std::array<std::vector<Field>, 4>, 2> fields;  // [layout][0 lum, 1..3 R G B][slot]
  std::array<std::vector<SlotLines>, 2> lines;              // [layout][slot]

  Classification classification;
  bool classified = false;
  std::uint64_t class_version = 0;
  BoardStats stats;

  [[nodiscard]] int slot_of(int t) const { return (head + t) % slots; }
  [[nodiscard]] const std::uint8_t* raw_slot(int slot) const {
    return raw.data() + static_cast<std::size_t>(slot) * pitch;
  }
  [[nodiscard]] glm::dvec3 spacing() const { return {factor.x, factor.y, factor.t}; }
  [[nodiscard]] glm::dvec3 offset() const;
};

// encode.cpp
std::uint16_t encode_normal(const glm::dvec3& direction);  // any length; zero: kNoNormal
glm::dvec3 decode_normal(std::uint16_t code);              // unit (kNoNormal: zero)
// Brings the encoding of `layout` up to date (classify + run-length encode
// the slots that changed).
void update_encoding(BoardMemory& memory, int layout, int threads);
// Brings the dense fields of `layout` up to date: luminance, and R, G, B
// when `rgb`.
void update_fields(BoardMemory& memory, int layout, bool rgb, int threads);
[[nodiscard]] inline const std::uint8_t* field_of(const BoardMemory& memory, int layout, int f, int slot) {
  if (layout == 0 && f == 0) return memory.lum[static_cast<std::size_t>(slot)].data();
  return memory.fields[static_cast<std::size_t>(layout)][static_cast<std::size_t>(f)][static_cast<std::size_t>(slot)]
      .data.data();
}

// shear_warp.cpp
// The principal viewing axis (0 x, 1 y, 2 t): the largest component of the
// viewing direction in board voxels (ties go to t, then y).
int principal_axis(const ViewTransform& view);
// The encoding (layout) that serves a principal axis.
inline int layout_for_axis(int axis) {
  return axis == 0 ? 1 : 0;
}
// Composites (or takes the extremum of) the slices into the base plane; the
// encoding or the fields of the principal axis must be up to date.
Result<void> shear_warp(const BoardMemory& memory, const RenderParams& params, int threads, BasePlane& base);
void warp_base_plane(const BasePlane& base, const RenderParams& params, int threads, Image& out);

}  // namespace stfx::volumepro
