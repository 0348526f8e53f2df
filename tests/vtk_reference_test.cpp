// The resampler against the reference: VTK's vtkImageReslice (python3-vtk9),
// on oblique planes through a real clip, in RGB and in grey (its first
// channel: grey volumes take kernels of their own). Nearest must be
// identical but for exact .5 ties, linear within 1, cubic within 2.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "io/load.h"
#include "sampling/resampler.h"
#include "test_support.h"

namespace stfx {
namespace {

constexpr std::size_t kFrames = 40;

bool vtk_available() {
  if (std::string(STFX_PYTHON).empty()) return false;
  return test::run_command(std::string(STFX_PYTHON) + " -c 'import vtk, numpy'").exit_code == 0;
}

class VtkReference : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!vtk_available()) return;
    auto reader = open_reader(test::source_path("tests/data/media/car-detection.mp4"), {});
    ASSERT_TRUE(reader) << reader.error().message;
    MemoryBudget budget(std::uint64_t{1} << 32);
    auto clip = load_clip(**reader, "car-detection.mp4", FrameRange{100, 100 + kFrames}, budget);
    ASSERT_TRUE(clip) << clip.error().message;
    clip_ = new Clip(std::move(clip.value()));
    // The same frames in the orders `stfx render` loads them in.
    for (const VoxelOrder order : {VoxelOrder::Strips, VoxelOrder::NarrowStrips}) {
      auto again = open_reader(test::source_path("tests/data/media/car-detection.mp4"), {});
      ASSERT_TRUE(again) << again.error().message;
      auto strips = load_clip(**again, "car-detection.mp4", FrameRange{100, 100 + kFrames}, budget, {}, order);
      ASSERT_TRUE(strips) << strips.error().message;
      ASSERT_EQ(strips->components[0].order(), order);
      strip_clips_.push_back(new Clip(std::move(strips.value())));
    }
    dir_ = new test::ScratchDir();
    std::ofstream out(dir_->file("volume.raw"), std::ios::binary);
    std::ofstream grey_out(dir_->file("grey.raw"), std::ios::binary);
    const Volume& v = clip_->components[0];
    const PlaneLayout grey_layout{v.layout().width, v.layout().height, 1};
    for (const VoxelOrder order : {VoxelOrder::Rows, VoxelOrder::Strips, VoxelOrder::NarrowStrips}) {
      auto grey = Volume::create(grey_layout, v.size(), budget, "grey", order);
      ASSERT_TRUE(grey) << grey.error().message;
      greys_.push_back(new Volume(std::move(grey.value())));
    }
    std::vector<std::uint8_t> first_channel(grey_layout.bytes());
    for (std::size_t t = 0; t < v.size(); ++t) {
      out.write(reinterpret_cast<const char*>(v.frame_at(t)), static_cast<std::streamsize>(v.layout().bytes()));
      for (std::size_t k = 0; k < first_channel.size(); ++k) first_channel[k] = v.frame_at(t)[3 * k];
      grey_out.write(reinterpret_cast<const char*>(first_channel.data()),
                     static_cast<std::streamsize>(first_channel.size()));
      for (Volume* grey : greys_) grey->push(first_channel.data());
    }
  }
  static void TearDownTestSuite() {
    delete clip_;
    for (const Clip* clip : strip_clips_) delete clip;
    strip_clips_.clear();
    for (const Volume* grey : greys_) delete grey;
    greys_.clear();
    delete dir_;
    clip_ = nullptr;
    dir_ = nullptr;
  }

  void SetUp() override {
    if (!vtk_available()) GTEST_SKIP() << "python3-vtk9 is not installed (apt-get install python3-vtk9)";
  }

  // Runs both resamplers on the RGB volume (channels 3) or its first channel
  // (1); returns our image and VTK's bytes.
  // Every oblique plane, RGB and grey, within `tolerance` of VTK.
  static void expect_every_plane_within(Interpolation interp, int tolerance);

  static void run_both(const Plane& plane, int w, int h, Interpolation interp, Image& ours, std::string& theirs,
                       int channels = 3) {
    ours.allocate({w, h, channels});
    SampleSettings settings;
    settings.interpolation = interp;
    settings.threads = 2;
    std::vector<const Volume*> volumes;
    if (channels == 3) {
      volumes.push_back(&clip_->components[0]);
      for (const Clip* clip : strip_clips_) volumes.push_back(&clip->components[0]);
    } else {
      volumes.assign(greys_.begin(), greys_.end());
    }
    resample(volumes[0]->view(), plane, ours, settings);
    for (std::size_t k = 1; k < volumes.size(); ++k) {
      Image rendered;
      rendered.allocate({w, h, channels});
      resample(volumes[k]->view(), plane, rendered, settings);
      ASSERT_EQ(rendered.pixels, ours.pixels) << "the voxel order changed the output";
    }
    const char* names[] = {"nearest", "linear", "cubic"};
    char plane_text[512];
    std::snprintf(plane_text, sizeof plane_text, "%.17g,%.17g,%.17g;%.17g,%.17g,%.17g;%.17g,%.17g,%.17g",
                  plane.origin.x, plane.origin.y, plane.origin.z, plane.u.x, plane.u.y, plane.u.z, plane.v.x, plane.v.y,
                  plane.v.z);
    const std::string out_path = dir_->file("vtk.raw");
    const std::string command = std::string(STFX_PYTHON) + " " + test::source_path("scripts/reference/vtk_reslice.py") +
                                " --input " + dir_->file(channels == 3 ? "volume.raw" : "grey.raw") + " --dims " +
                                std::to_string(clip_->format.width) + " " + std::to_string(clip_->format.height) + " " +
                                std::to_string(kFrames) + " " + std::to_string(channels) + " --plane='" + plane_text +
                                "' --size " + std::to_string(w) + "x" + std::to_string(h) + " --interp " +
                                names[static_cast<int>(interp)] + " --output " + out_path;
    const auto result = test::run_command(command);
    ASSERT_EQ(result.exit_code, 0) << result.output;
    theirs = test::read_file(out_path);
    ASSERT_EQ(theirs.size(), ours.pixels.size());
  }

  static inline Clip* clip_ = nullptr;
  static inline std::vector<Clip*> strip_clips_;  // in the orders of stfx render
  static inline std::vector<Volume*> greys_;      // channel 0, in rows, strips and narrow strips
  static inline test::ScratchDir* dir_ = nullptr;
};

// Oblique planes: tilted into time both ways, rotated in x-y, partly outside.
std::vector<Plane> oblique_planes() {
  return {
      plane_from_axes({-0.5, -0.5, 3.3}, {0.97, 0.02, 0.04}, {-0.03, 0.99, 0.03}),
      plane_from_axes({-40.25, 10.7, 30.1}, {1.05, -0.1, -0.05}, {0.07, 0.93, -0.02}),
      plane_from_axes({300.2, -0.5, -0.5}, {0.01, 0.0, 0.0521}, {0.0, 1.0, 0.0}),  // x-t cross-section
  };
}

bool is_tie(const Plane& plane, int i, int j) {
  const glm::dvec3 p = sample_point(plane, i, j);
  for (int a = 0; a < 3; ++a) {
    const double frac = p[a] - std::floor(p[a]);
    if (std::fabs(frac - 0.5) < 1e-6) return true;
  }
  return false;
}

TEST_F(VtkReference, NearestIsIdenticalButForExactTies) {
  for (const Plane& plane : oblique_planes()) {
    Image ours;
    std::string theirs;
    run_both(plane, 768, 432, Interpolation::Nearest, ours, theirs);
    int mismatches = 0;
    int ties = 0;
    for (int j = 0; j < 432; ++j) {
      for (int i = 0; i < 768; ++i) {
        for (int c = 0; c < 3; ++c) {
          const std::size_t k = (static_cast<std::size_t>(j) * 768 + i) * 3 + c;
          if (ours.pixels[k] != static_cast<std::uint8_t>(theirs[k])) {
            if (is_tie(plane, i, j)) {
              ++ties;
            } else {
              ++mismatches;
            }
          }
        }
      }
    }
    EXPECT_EQ(mismatches, 0) << "ties: " << ties;
  }
}

void expect_within(const Image& ours, const std::string& theirs, int tolerance) {
  int worst = 0;
  std::size_t over = 0;
  for (std::size_t k = 0; k < theirs.size(); ++k) {
    const int d = std::abs(static_cast<int>(ours.pixels[k]) - static_cast<int>(static_cast<std::uint8_t>(theirs[k])));
    worst = std::max(worst, d);
    if (d > tolerance) ++over;
  }
  EXPECT_LE(worst, tolerance) << over << " samples over the tolerance";
}

// Every plane, RGB and grey (each in every voxel order stfx render loads).
void VtkReference::expect_every_plane_within(Interpolation interp, int tolerance) {
  for (const int channels : {3, 1}) {
    for (const Plane& plane : oblique_planes()) {
      SCOPED_TRACE(channels == 3 ? "rgb" : "grey");
      Image ours;
      std::string theirs;
      run_both(plane, 768, 432, interp, ours, theirs, channels);
      expect_within(ours, theirs, tolerance);
    }
  }
}

TEST_F(VtkReference, LinearAgreesWithinOneInRgbAndGrey) {
  expect_every_plane_within(Interpolation::Linear, 1);
}

TEST_F(VtkReference, CubicAgreesWithinTwoInRgbAndGrey) {
  expect_every_plane_within(Interpolation::Cubic, 2);
}

TEST_F(VtkReference, OutputLargerThanTheVolumeGetsTheSameBackground) {
  const Plane plane = plane_from_axes({-100.5, -60.5, 5.5}, {1.1, 0.05, 0.1}, {-0.02, 1.2, 0.05});
  Image ours;
  std::string theirs;
  run_both(plane, 900, 500, Interpolation::Linear, ours, theirs);
  expect_within(ours, theirs, 1);
}

}  // namespace
}  // namespace stfx
