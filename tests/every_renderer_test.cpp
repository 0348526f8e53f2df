// Every renderer the table offers runs every shipped piece, with the same
// frames: each piece replayed from real footage (200 frames of a street
// clip, under the virtual clock) through `--renderer software`, `volumepro`
// and, where EGL works, `gles`. The pieces cover the three ways effects
// sample: planes (thesis-effects), time maps (slit-scan), Liquid Time's
// per-pixel delays and a surface's points (elastic-screen), and the visitor
// effect's three modes (the newest frame read back, delays). The board samples with the CPU's own code, so its frames
// must hash alike; the GPU's too: its linear planes blend in the CPU
// kernels' integers, except at the volume's borders where both blend in
// float (backends/gles: "within 1"), so a frame whose hash differs must be
// within one level (on Mesa's llvmpipe all 200 frames of every piece agree).
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"

namespace stfx {
namespace {

constexpr int kFrames = 200;

test::CommandResult run_on(const std::string& piece, const std::string& renderer, const std::string& frames = "") {
  // A shipped piece by name, or a test piece by its path in the source tree.
  const std::string path = piece.find('/') != std::string::npos ? piece : "config/" + piece + ".toml";
  return test::run_stfx("run " + test::source_path(path) +
                        " --source 'file:" + test::source_path("tests/data/media/car-detection.mp4") +
                        "' --virtual-clock --count " + std::to_string(kFrames) + " --hash -q --threads 2 --renderer " +
                        renderer + (frames.empty() ? "" : " -o '" + frames + "'"));
}

std::vector<unsigned char> pixels_of(const std::string& path) {
  auto input = OIIO::ImageInput::open(path);
  if (!input) return {};
  const OIIO::ImageSpec& spec = input->spec();
  std::vector<unsigned char> pixels(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
  if (!input->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, pixels.data())) return {};
  return pixels;
}

class EveryRenderer : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryRenderer, RunsThePieceWithTheSoftwareRenderersFrames) {
  const std::string piece = GetParam();
  test::ScratchDir dir;
  const auto software = run_on(piece, "software", dir.file("s%04d.png"));
  ASSERT_EQ(software.exit_code, 0) << software.output;
  const auto expected = test::frame_hashes(software.output);
  ASSERT_EQ(expected.size(), static_cast<std::size_t>(kFrames)) << software.output;

  const auto board = run_on(piece, "volumepro");
  ASSERT_EQ(board.exit_code, 0) << board.output;
  EXPECT_EQ(test::frame_hashes(board.output), expected) << "volumepro differs from software on " << piece;

  const auto gles = run_on(piece, "gles", dir.file("g%04d.png"));
  if (gles.exit_code != 0 && gles.output.find("not available") != std::string::npos) {
    std::cout << "gles not compared here: " << gles.output << "\n";
    return;
  }
  ASSERT_EQ(gles.exit_code, 0) << gles.output;
  const auto got = test::frame_hashes(gles.output);
  ASSERT_EQ(got.size(), expected.size());
  int differing_frames = 0;
  for (const auto& [k, hash] : expected) {
    if (got.at(k) == hash) continue;
    ++differing_frames;
    char name[32];
    std::snprintf(name, sizeof name, "%04d.png", k);
    const auto a = pixels_of(dir.file(std::string("s") + name));
    const auto b = pixels_of(dir.file(std::string("g") + name));
    ASSERT_EQ(a.size(), b.size()) << "frame " << k;
    ASSERT_FALSE(a.empty()) << "frame " << k;
    int worst = 0;
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(int{a[i]} - int{b[i]}));
    EXPECT_LE(worst, 1) << "gles frame " << k << " of " << piece;
  }
  std::cout << piece << ": gles hashes like software on " << kFrames - differing_frames << " of " << kFrames
            << " frames, the rest within one level\n";
  if (piece != "thesis-effects") {
    EXPECT_EQ(differing_frames, 0) << "time maps and delays are exact on the GPU";
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedPieces, EveryRenderer,
                         ::testing::Values("thesis-effects", "slit-scan", "liquid-time", "elastic-screen", "visitors",
                                           "tests/data/pieces/visitors-echo.toml",
                                           "tests/data/pieces/visitors-remove.toml"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           std::string name = param_info.param;
                           // A test piece's path: its file name without .toml.
                           if (name.find('/') != std::string::npos) name = std::filesystem::path(name).stem().string();
                           for (char& c : name) {
                             if (c == '-') c = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace stfx
