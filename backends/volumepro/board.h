// The VolumePro-style board (issue 5): a device model. Its API is shaped like
// a volume-rendering board's (VolumePro's VLI): a context (`Board`) with a
// voxel capacity, a volume resident in the board's memory that a new frame
// updates one slice at a time, classification lookup tables, one cut plane,
// one crop box, rendering into a base-plane image and a 2D warp of that
// image. This model implements it in software with the shear-warp
// factorisation (Lacroute & Levoy 1994; backends/volumepro/shear_warp.h); a
// real card or an FPGA could implement the same calls.
//
// Coordinates: board voxel (x, y, t) has its centre at integer coordinates
// (t = 0 the oldest slice held). The board maps them to the caller's world
// (the voxel space of the STV, view/view.h) as world = spacing * voxel +
// offset per axis: spacing 1 and offset 0 unless the volume was downsampled
// to fit (then one board voxel is the mean of spacing.x x spacing.y x
// spacing.t voxels).
//
// Ownership: a Board owns its memory; pixels and images passed to a call are
// borrowed for that call.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "core/result.h"
#include "stv/frame.h"
#include "stv/volume.h"

namespace stfx::volumepro {

struct Extent {
  int x = 0;
  int y = 0;
  int t = 0;
  bool operator==(const Extent&) const = default;
};

inline constexpr int kMaxSide = 16384;  // voxels along any one axis (runs keep 16-bit positions)

struct BoardConfig {
  // Voxels the board's memory holds, of any shape (each side up to
  // kMaxSide); default 512^3 = 134217728 (a 768x432 STV of 404 frames).
  std::uint64_t capacity = std::uint64_t{512} * 512 * 512;
  // A volume over the capacity is downsampled (integer box factors:
  // spatially by up to 4 per side, else the same factor on all three axes)
  // instead of refused.
  bool downsample = false;
  int threads = 0;   // rendering threads, 0: all cores
  int lut_bits = 8;  // the table the renderer builds from a view's transfer function: 8 or 12
};

// "capacity=256x256x256&downsample=1&threads=2&lut=12" (the options of
// `--renderer volumepro?...`; capacity as WxHxD or a voxel count); clear
// errors for unknown keys and bad values.
Result<BoardConfig> parse_board_options(std::string_view options);
// One line: "capacity 134217728 voxels (512^3), refuses larger volumes, 8-bit tables".
std::string describe(const BoardConfig& config);

// Classification table, indexed by a voxel's luminance (grey volumes: the
// value; RGB: 0.299 R + 0.587 G + 0.114 B): 8 bits (256 entries, the
// luminance rounded) or 12 bits (4096 entries, 16 x the luminance rounded).
struct Lut {
  std::vector<float> opacity;                       // per entry, in [0, 1], per voxel of path
  std::vector<std::array<std::uint8_t, 3>> colour;  // per entry
};
// Clear errors: size not 256 or 4096, colour and opacity sizes differ, an
// opacity outside [0, 1] or not a number.
Result<void> check_lut(const Lut& lut);
// 8 or 12 (the table must be valid).
int lut_bits(const Lut& lut);

// How voxels are classified (changes re-encode the whole volume).
struct Classification {
  Lut lut;
  bool voxel_colour = false;  // colour from the voxel's RGB (RGB volumes) instead of the table's
  // Gradient-magnitude opacity modulation: opacity x gradient_table[min(255,
  // round(|g|))], g the central-difference gradient of the luminance in
  // luminance per world voxel.
  bool gradient_opacity = false;
  std::array<float, 256> gradient_table{};
  // Keep each voxel's quantised gradient direction (needed for shading).
  bool normals = false;
};

// Phong shading with a headlight, evaluated per view into a reflectance
// table over the quantised normals: colour x min(.., ambient + diffuse
// |n.v| + specular |n.v|^shininess) (light and half vector along the view).
struct Shading {
  bool enabled = false;  // needs Classification::normals
  double ambient = 0.12;
  double diffuse = 0.68;
  double specular = 0.2;
  double shininess = 32;
};

// One oblique cut plane: voxels at signed distance d = n.p (n normalised, p
// in board voxels) in [distance, distance + thickness] are kept with weight
// 1, falling linearly to 0 over `falloff` voxels on either side; nothing
// beyond. `exclude` keeps the complement (weight 1 - w).
struct CutPlane {
  bool enabled = false;
  glm::dvec3 normal{0, 0, 1};
  double distance = 0;
  double thickness = 1;
  double falloff = 0;
  bool exclude = false;
};

// Voxels with lo <= (x, y, t) <= hi (inclusive, board voxels) are kept.
struct CropBox {
  bool enabled = false;
  std::array<int, 3> lo{0, 0, 0};
  std::array<int, 3> hi{0, 0, 0};
};

enum class RayMode { Composite, Mip, MinIp };

// The camera in board voxels: image pixel (i, j) (spanning [i, i+1)) looks
// through origin + i * right + j * down; parallel rays go along `forward`,
// perspective ones from `eye`. `forward` is the viewing direction in board
// voxels per world voxel (a unit vector in the world), so that opacity is
// corrected for the world distance between samples.
struct ViewTransform {
  int width = 0;
  int height = 0;
  glm::dvec3 origin{0};
  glm::dvec3 right{1, 0, 0};
  glm::dvec3 down{0, 1, 0};
  glm::dvec3 forward{0, 0, 1};
  bool perspective = false;
  glm::dvec3 eye{0};
};

struct RenderParams {
  RayMode mode = RayMode::Composite;
  ViewTransform view;
  CutPlane cut;
  CropBox crop;
  Shading shading;
  // MIP / MinIP: per RGB channel (RGB volumes) instead of the luminance.
  bool per_channel = false;
  // MIP / MinIP: samples whose luminance is outside [low, high] are ignored
  // (composite: thresholds belong in the table).
  double window_low = -std::numeric_limits<double>::infinity();
  double window_high = std::numeric_limits<double>::infinity();
  std::array<std::uint8_t, 3> background{0, 0, 0};
  int threads = 0;  // 0: the board's
};

// The intermediate image of shear-warp: one pixel per voxel of the slices,
// sheared so that every ray is a column of the base plane. Composite:
// premultiplied R, G, B, A (colour 0..255); MIP / MinIP: the extremum per
// channel (1 or 3), -1 (MIP) or 256 (MinIP) where no sample passed.
struct BasePlane {
  RayMode mode = RayMode::Composite;
  int width = 0;
  int height = 0;
  int channels = 4;
  std::vector<float> pixels;
  // Image pixel centre (px + 0.5, py + 0.5, 1) -> base-plane position (u, v,
  // w) (pixel (i, j) at u/w = i, v/w = j): affine for parallel projection,
  // projective for perspective.
  std::array<double, 9> warp{};
};

// What the board did, for tests and benchmarks.
struct BoardStats {
  std::uint64_t slices_encoded = 0;  // slot encodings (classify + run-length encode)
  std::uint64_t voxels_classified = 0;
  int principal_axis = -1;  // of the last render: 0 x, 1 y, 2 t
};

struct BoardMemory;  // the board's memory (board_memory.h)

class Board {
 public:
  explicit Board(const BoardConfig& config = {});
  ~Board();
  Board(Board&&) noexcept;
  Board& operator=(Board&&) noexcept;
  Board(const Board&) = delete;
  Board& operator=(const Board&) = delete;

  [[nodiscard]] const BoardConfig& config() const { return config_; }

  // Makes the board hold a rolling volume of `frames` frames of `layout` (1
  // to 4 channels of 8 bits). Over the capacity: a clear error, or (config
  // downsample) integer box factors that make it fit.
  Result<void> allocate(const PlaneLayout& layout, int frames);
  // The newest frame (layout.bytes(), rows packed): updates one slice (the
  // oldest once the volume is full); only that slice is re-encoded, at the
  // next render.
  Result<void> update_slice(const std::uint8_t* pixels);

  // The board's volume: voxels per axis, t the slices held.
  [[nodiscard]] Extent dims() const;
  [[nodiscard]] int channels() const;
  [[nodiscard]] glm::dvec3 spacing() const;
  [[nodiscard]] glm::dvec3 offset() const;  // world = spacing * voxel + offset
  // The resident voxels in time order (valid until the next update).
  [[nodiscard]] VolumeView voxels() const;

  Result<void> set_classification(const Classification& classification);

  // Shear-warp, step one: the sheared base plane (classifies and encodes
  // what changed first).
  Result<void> render_base_plane(const RenderParams& params, BasePlane& base);
  // Step two: the 2D warp into `out` (allocated here: the view's size, RGB).
  void warp(const BasePlane& base, const RenderParams& params, Image& out) const;
  // Both.
  Result<void> render(const RenderParams& params, Image& out);

  [[nodiscard]] const BoardStats& stats() const;

 private:
  BoardConfig config_;
  std::unique_ptr<BoardMemory> memory_;
};

}  // namespace stfx::volumepro
