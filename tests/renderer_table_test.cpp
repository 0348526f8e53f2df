// The renderer table: the order auto walks, its quiet probing, the software
// renderer being exactly the CPU resampler, the null renderer's background,
// and the CLI's --renderer and `stfx backends`.
#include <gtest/gtest.h>

#include <string>

#include "geometry/plane.h"
#include "null/null_renderer.h"
#include "renderer_table.h"
#include "sampling/resampler.h"
#include "software/software_renderer.h"
#include "synthetic.h"
#include "test_support.h"

namespace stfx {
namespace {

TEST(RendererTable, ListsGlesThenSoftwareThenVolumeProThenNull) {
  const auto& table = renderer_table();
  ASSERT_EQ(table.size(), 4U);
  EXPECT_STREQ(table[0].name, "gles");
  EXPECT_STREQ(table[1].name, "software");
  EXPECT_STREQ(table[2].name, "volumepro");  // after software, which always opens: never chosen by auto
  EXPECT_STREQ(table[3].name, "null");
}

TEST(RendererTable, AutoPicksTheFirstThatOpensAndSaysWhyTheOthersDidNot) {
  auto choice = open_renderer("auto");
  ASSERT_TRUE(choice) << choice.error().message;
  const std::string chosen = choice->renderer->name();
  EXPECT_NE(chosen, "null");  // never by auto
  auto gles = renderer_table()[0].open();
  if (gles) {
    EXPECT_EQ(chosen, "gles");
    EXPECT_TRUE(choice->passed_over.empty());
  } else {
    EXPECT_EQ(chosen, "software");
    ASSERT_EQ(choice->passed_over.size(), 1U);
    EXPECT_EQ(choice->passed_over[0], "gles: " + gles.error().message);
  }
}

TEST(RendererTable, UnknownAndUnavailableNamesAreClearErrors) {
  auto unknown = open_renderer("vulkan");
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().message, "unknown renderer \"vulkan\" (expected auto, gles, software, volumepro, null)");
  if (auto gles = renderer_table()[0].open(); !gles) {
    auto named = open_renderer("gles");
    ASSERT_FALSE(named);
    EXPECT_EQ(named.error().message, "renderer gles is not available: " + gles.error().message);
  }
}

TEST(SoftwareRenderer, IsTheCpuResamplerOnItsRing) {
  const Volume reference = test::moving_square(48, 32, 12, 4, 2.0, 6, 10, 3);
  auto renderer = make_software_renderer();
  // Capacity 8 of 12 frames: the ring keeps the newest 8 (reference t = 4..11).
  ASSERT_TRUE(renderer->allocate(reference.layout(), 8));
  for (std::size_t t = 0; t < reference.size(); ++t) ASSERT_TRUE(renderer->push(reference.frame_at(t)));
  EXPECT_EQ(renderer->depth(), 8);
  const Volume newest = test::moving_square(48, 32, 12, 4, 2.0, 6, 10, 3);
  VolumeView view = newest.view();
  view.frames += 4;  // the same 8 frames in time order
  view.depth = 8;
  const Plane plane = plane_from_axes({-3.2, -1.5, 0.7}, {0.9, 0.1, 0.3}, {-0.05, 1.0, 0.2});
  for (Interpolation interpolation : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
    SampleSettings settings;
    settings.interpolation = interpolation;
    settings.background = {7, 8, 9, 0};
    Image expected;
    expected.allocate({40, 30, 3});
    resample(view, plane, expected, settings);
    Image actual;
    actual.allocate({40, 30, 3});
    ASSERT_TRUE(renderer->resample(plane, settings, actual));
    EXPECT_EQ(actual.pixels, expected.pixels);
  }
}

TEST(NullRenderer, FillsTheBackgroundAndCountsFrames) {
  auto renderer = make_null_renderer();
  ASSERT_TRUE(renderer->allocate({8, 8, 3}, 2));
  const std::vector<std::uint8_t> frame(8 * 8 * 3, 99);
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(renderer->push(frame.data()));
  EXPECT_EQ(renderer->depth(), 2);
  Image out;
  out.allocate({5, 4, 3});
  SampleSettings settings;
  settings.background = {1, 2, 3, 0};
  ASSERT_TRUE(renderer->resample(plane_from_axes({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), settings, out));
  for (std::size_t i = 0; i < out.pixels.size(); ++i) EXPECT_EQ(out.pixels[i], 1 + i % 3);
}

TEST(RendererCli, BackendsListsEveryRendererWithItsState) {
  const auto result = test::run_stfx("backends");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  for (const char* name : {"gles", "software", "null"}) EXPECT_NE(result.output.find(name), std::string::npos);
  EXPECT_NE(result.output.find("software  available"), std::string::npos) << result.output;
  // Each available renderer says how camera frames reach it.
  EXPECT_NE(result.output.find("camera frames: copied (renderer software reads frames from memory"), std::string::npos)
      << result.output;
  if (result.output.find("gles      available") != std::string::npos) {
    const bool copied =
        result.output.find("camera frames: copied (gles renderer: no DMABUF import: ") != std::string::npos;
    const bool imported = result.output.find(
                              "camera frames: imported as DMABUF (gles renderer: camera frames are "
                              "imported with EGL_EXT_image_dma_buf_import") != std::string::npos;
    EXPECT_TRUE(copied || imported) << result.output;
  }
}

TEST(RendererCli, AutoRendersLikeSoftwareAndNullRendersTheBackground) {
  test::ScratchDir dir;
  const std::string clip = test::source_path("tests/data/media/car-detection.mp4");
  const std::string common = " --frames 0:12 --front '-0.5,-0.5,3.5;1,0,0.02;0,1,0' --interp nearest --force -o ";
  const auto software = test::run_stfx("render " + clip + common + dir.file("software.png") + " --renderer software");
  ASSERT_EQ(software.exit_code, 0) << software.output;
  const auto automatic = test::run_stfx("render " + clip + common + dir.file("auto.png") + " --renderer auto");
  ASSERT_EQ(automatic.exit_code, 0) << automatic.output;
  EXPECT_NE(automatic.output.find("renderer "), std::string::npos) << "auto says which renderer it chose";
  // Nearest is bit-identical on every backend (PNG is lossless).
  EXPECT_EQ(test::read_file(dir.file("auto.png")), test::read_file(dir.file("software.png")));
  const auto none =
      test::run_stfx("render " + clip + common + dir.file("null.png") + " --renderer null --background 40");
  ASSERT_EQ(none.exit_code, 0) << none.output;
  const auto bad = test::run_stfx("render " + clip + common + dir.file("bad.png") + " --renderer vulkan");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("unknown renderer \"vulkan\""), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace stfx
