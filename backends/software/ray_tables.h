// The per-render tables of the software ray caster (ray_march.cpp): the
// transfer function's tables, the threshold window in float, and what
// empty-space skipping needs (bricks skipped statically, cube radii for jumps
// and runs, the content's depth range). Internal to the software backend.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "software/ray_bricks.h"
#include "software/ray_caster.h"
#include "software/ray_sampling.h"
#include "view/view.h"

namespace stfx::ray {

constexpr double kMargin = 1e-3;  // brick tests are conservative by this much (float rounding)

struct ViewTables {
  // `bricks` null: no skipping. All three are borrowed and must outlive the
  // tables (the ray caster's Caster holds both).
  ViewTables(const ViewSettings& settings, const BrickMap* bricks, const ViewGeometry& geometry, int channels)
      : window(threshold_window(settings)), settings_(settings), bricks_(bricks), geometry_(geometry) {
    build_tables();
    build_float_window();
    if (bricks_ != nullptr) build_static_skip();
    if (bricks_ != nullptr && !geometry_.perspective) build_content_depth(channels);
  }

  [[nodiscard]] bool passes(float lum) const { return lum >= low && lum <= high; }
  // Whether no sample with a luminance in [min, max] can contribute,
  // whatever the ray has seen.
  [[nodiscard]] bool skips_statically(float min, float max) const;

  ThresholdWindow window;
  // The window in float: the float bounds a float passes exactly when it
  // passes the double ones (low rounded up, high rounded down).
  float low = -std::numeric_limits<float>::infinity();
  float high = std::numeric_limits<float>::infinity();
  std::array<Floats4, 256> ramp{};  // colour, 1
  // Composite's entries: alpha times the ramp, and 1 - alpha; entry
  // kNothing (past the luminances) adds nothing and keeps all the light.
  static constexpr int kNothing = 256;
  std::array<Floats4, 257> weighted{};
  std::array<float, 257> keep{};
  std::array<float, 256> alpha{};
  std::array<int, 257> prefix{};  // nonzero alphas below each index
  std::vector<std::uint8_t> static_skip;
  std::vector<std::uint8_t> cube_radius;  // see build_static_skip
  std::vector<std::uint8_t> run_radius;   // see build_run_radius
  ContentDepth content;                   // with clip_to_content, see build_content_depth
  int transparent_up_to = -1;             // the luminances 0 .. this have no opacity
  float seed = 0;                         // with seeds: MIP / MinIP's clipped samples were all this
  bool seeds = false;
  bool clip_to_content = false;
  bool window_all = false;  // every luminance passes the window

 private:
  void build_tables();
  void build_float_window();
  void build_static_skip();
  void build_run_radius();
  void build_content_depth(int channels);

  const ViewSettings& settings_;
  const BrickMap* bricks_;
  const ViewGeometry& geometry_;
};

}  // namespace stfx::ray
