// Surfaces against an independent model: scripts/reference/surface_model.py
// evaluates each kind from the documented semantics in numpy (its own
// Cox-de Boor recursion, its own bilinear map, quadric roots and mesh
// coverage) at the pixel centres and samples a real clip with the planes'
// rules. Nearest must be identical, linear within 1 (the kernels blend in
// fixed point).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "geometry/surface_file.h"
#include "io/load.h"
#include "sampling/surface_resampler.h"
#include "test_support.h"

namespace stfx {
namespace {

constexpr int kFrames = 40;

bool numpy_available() {
  if (std::string(STFX_PYTHON).empty()) return false;
  return test::run_command(std::string(STFX_PYTHON) + " -c 'import numpy, tomllib'").exit_code == 0;
}

class SurfaceReference : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!numpy_available()) return;
    auto reader = open_reader(test::source_path("tests/data/media/car-detection.mp4"), {});
    ASSERT_TRUE(reader) << reader.error().message;
    MemoryBudget budget(std::uint64_t{1} << 32);
    auto clip = load_clip(**reader, "car-detection.mp4", FrameRange{100, 100 + kFrames}, budget);
    ASSERT_TRUE(clip) << clip.error().message;
    clip_ = new Clip(std::move(clip.value()));
    dir_ = new test::ScratchDir();
    std::ofstream out(dir_->file("volume.raw"), std::ios::binary);
    const Volume& v = clip_->components[0];
    for (std::size_t t = 0; t < v.size(); ++t) {
      out.write(reinterpret_cast<const char*>(v.frame_at(t)), static_cast<std::streamsize>(v.layout().bytes()));
    }
    // A 64 x 36 map: a ramp with a bump, as an 8-bit PGM.
    std::ofstream map(dir_->file("map.pgm"), std::ios::binary);
    map << "P5\n64 36\n255\n";
    for (int y = 0; y < 36; ++y) {
      for (int x = 0; x < 64; ++x) {
        const double bump = std::exp(-((x - 40) * (x - 40) + (y - 12) * (y - 12)) / 60.0);
        map.put(static_cast<char>(std::lround(std::min(255.0, 2.0 * x + 120.0 * bump + y))));
      }
    }
    // Three of the four triangles of the (u, v) square: its left quarter uncovered.
    std::ofstream mesh(dir_->file("sheet.obj"));
    mesh << "v -0.5 -0.5 3\nv 767.5 -0.5 30\nv -0.5 431.5 12\nv 767.5 431.5 36\nv 383.5 215.5 20.5\n"
            "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nvt 0.5 0.5\n"
            "f 1/1 2/2 5/5\nf 2/2 4/4 5/5\nf 4/4 3/3 5/5\n";
  }
  static void TearDownTestSuite() {
    delete clip_;
    delete dir_;
    clip_ = nullptr;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (!numpy_available()) GTEST_SKIP() << "/usr/bin/python3 with numpy is needed (apt-get install python3-numpy)";
  }

  // Frame k of `toml` sampled by stfx and by the model, compared.
  static void expect_agree(const std::string& name, const std::string& toml, int k, Interpolation interp, int out_w,
                           int out_h) {
    const std::string path = dir_->file(name + ".toml");
    std::ofstream(path) << toml;
    MemoryBudget budget(std::uint64_t{1} << 30);
    auto file = read_surface_file(path, budget);
    ASSERT_TRUE(file) << file.error().message;
    const Volume& v = clip_->components[0];
    const VolumeExtent extent{v.layout().width, v.layout().height, kFrames};
    auto made = SurfacePath::create(file->surfaces, file->between, file->slices.value_or(0), extent);
    ASSERT_TRUE(made) << made.error().message;
    SurfaceGrid grid;
    grid.allocate(out_w, out_h);
    SurfacePath::FillOptions options;
    options.threads = 2;
    ASSERT_TRUE(made->fill(k, options, grid));
    Image ours;
    ours.allocate({out_w, out_h, 3});
    SampleSettings settings;
    settings.interpolation = interp;
    settings.threads = 2;
    ASSERT_TRUE(resample_points(v.view(), grid, ours, settings));

    const std::string out_path = dir_->file(name + ".model.raw");
    const char* names[] = {"nearest", "linear", "cubic"};
    const std::string command =
        std::string(STFX_PYTHON) + " " + test::source_path("scripts/reference/surface_model.py") + " " +
        dir_->file("volume.raw") + " " + std::to_string(v.layout().width) + " " + std::to_string(v.layout().height) +
        " " + std::to_string(kFrames) + " 3 " + path + " " + std::to_string(k) + " " + std::to_string(out_w) + " " +
        std::to_string(out_h) + " " + names[static_cast<int>(interp)] + " " + out_path;
    const auto result = test::run_command(command);
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const std::string theirs = test::read_file(out_path);
    ASSERT_EQ(theirs.size(), ours.pixels.size());
    int worst = 0;
    std::size_t differing = 0;
    std::size_t background = 0;
    for (std::size_t n = 0; n < theirs.size(); ++n) {
      const int d = std::abs(static_cast<int>(ours.pixels[n]) - static_cast<unsigned char>(theirs[n]));
      worst = std::max(worst, d);
      differing += d != 0 ? 1 : 0;
      background += grid.x[n / 3] == kNoPoint ? 1 : 0;
    }
    if (interp == Interpolation::Nearest) {
      EXPECT_EQ(differing, 0U) << name << ": nearest must be identical";
    } else {
      EXPECT_LE(worst, 1) << name << ": " << differing << " channel values differ";
    }
    // The surface must reach into the clip (not a test of background only).
    EXPECT_LT(background, theirs.size() / 2) << name;
  }

  static void expect_agree_both(const std::string& name, const std::string& toml, int k = 0) {
    expect_agree(name + "-nearest", toml, k, Interpolation::Nearest, 768, 432);
    expect_agree(name + "-linear", toml, k, Interpolation::Linear, 768, 432);
    expect_agree(name + "-linear-small", toml, k, Interpolation::Linear, 301, 177);
  }

  static inline Clip* clip_ = nullptr;
  static inline test::ScratchDir* dir_ = nullptr;
};

TEST_F(SurfaceReference, HeightfieldFromAMapImage) {
  expect_agree_both("heightfield", R"(between = "explicit"
[[surface]]
kind = "heightfield"
map = "map.pgm"
t_black = 2
t_white = 37.25
)");
}

TEST_F(SurfaceReference, QuadricsInVoxelAndUnitSpaceWithBothRoots) {
  // t = 5 + 0.0768 x - 1e-4 x^2 + 0.0648 y - 1.5e-4 y^2 (a paraboloid's cap).
  expect_agree_both("paraboloid", R"(between = "explicit"
[[surface]]
kind = "quadric"
coefficients = [-1e-4, -1.5e-4, 0, 0, 0, 0, 0.0768, 0.0648, -1, 5]
)");
  // The thesis's Code Sample 1 coefficients in the lattice's unit space.
  for (const char* root : {"low", "high"}) {
    expect_agree_both(std::string("thesis-quadric-") + root, std::string(R"(between = "explicit"
[[surface]]
kind = "quadric"
coefficients = [0.5, 1, 0.2, 0, 0.1, 0, 0, 0.2, 0, 0]
value = 0.6
space = "unit"
root = ")") + root + "\"\n");
  }
}

TEST_F(SurfaceReference, BezierAndRationalNurbs) {
  expect_agree_both("bezier", R"(between = "explicit"
[[surface]]
kind = "bezier"
size = [4, 3]
points = [[-0.5, -0.5, 2], [250, 10, 30], [500, -20, 5], [767.5, -0.5, 20],
          [-10, 200, 38], [260, 230, 1], [520, 190, 25], [780, 215, 10],
          [-0.5, 431.5, 4], [250, 440, 35], [500, 420, 12], [767.5, 431.5, 30]]
)");
  expect_agree_both("nurbs", R"(between = "explicit"
[[surface]]
kind = "nurbs"
size = [5, 4]
degree = [3, 2]
knots_u = [0, 0, 0, 0, 0.3, 1, 1, 1, 1]
weights = [1, 2, 0.5, 1, 1,  1, 1, 3, 1, 1,  0.7, 1, 1, 1, 2,  1, 1, 1, 0.5, 1]
points = [[-0.5, -0.5, 2], [190, 0, 30], [380, -5, 5], [570, 0, 20], [767.5, -0.5, 8],
          [0, 140, 38], [190, 150, 1], [380, 140, 25], [570, 145, 10], [770, 140, 30],
          [0, 290, 4], [190, 280, 35], [380, 290, 12], [570, 290, 30], [765, 285, 2],
          [-0.5, 431.5, 20], [190, 431.5, 5], [380, 431.5, 36], [570, 431.5, 14], [767.5, 431.5, 25]]
)");
}

TEST_F(SurfaceReference, MeshWithAnUncoveredPart) {
  expect_agree_both("mesh", R"(between = "explicit"
[[surface]]
kind = "mesh"
file = "sheet.obj"
)");
}

TEST_F(SurfaceReference, WarpBetweenABezierAndAHeightfield) {
  expect_agree_both("warp", R"(slices = 5
between = "warp"
[[surface]]
kind = "bezier"
size = [2, 2]
points = [[-0.5, -0.5, 2], [767.5, -0.5, 30], [-0.5, 431.5, 10], [767.5, 431.5, 38]]
[[surface]]
kind = "heightfield"
map = "map.pgm"
t_black = 30
t_white = 5
)",
                    2);
}

}  // namespace
}  // namespace stfx
