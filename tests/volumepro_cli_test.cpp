// The VolumePro-style renderer in the renderer table (after software, named
// only, with options) and on the CLI: `stfx backends` describes the board;
// `stfx view` matches the software caster (the default MIP exactly),
// refuses a volume over the capacity with the reason; `stfx render` and
// `stfx run` sample planes through the board bit-identically to software.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "io/format.h"
#include "renderer_table.h"
#include "test_support.h"

namespace stfx {
namespace {

double psnr(const Image& a, const Image& b) {
  EXPECT_EQ(a.layout, b.layout);
  if (a.pixels.size() != b.pixels.size() || a.pixels.empty()) return 0;
  double sum = 0;
  for (std::size_t k = 0; k < a.pixels.size(); ++k) {
    const double d = static_cast<double>(a.pixels[k]) - b.pixels[k];
    sum += d * d;
  }
  const double mse = sum / static_cast<double>(a.pixels.size());
  return mse == 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
}

TEST(VolumePro, TheTableOffersItByNameOnly) {
  const auto& table = renderer_table();
  std::vector<std::string> names;
  for (const RendererEntry& entry : table) names.push_back(entry.name);
  const auto software = std::find(names.begin(), names.end(), "software");
  ASSERT_NE(software, names.end());
  ASSERT_NE(software + 1, names.end());
  EXPECT_EQ(*(software + 1), "volumepro");
  auto automatic = open_renderer("auto");
  ASSERT_TRUE(automatic);
  EXPECT_STRNE(automatic->renderer->name(), "volumepro");
  auto named = open_renderer("volumepro?capacity=64x64x64&downsample=1");
  ASSERT_TRUE(named) << named.error().message;
  EXPECT_STREQ(named->renderer->name(), "volumepro");
  EXPECT_TRUE(named->renderer->allocate({128, 128, 1}, 64));  // downsampled 2x2 to fit
  auto bad = open_renderer("volumepro?turbo=1");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("unknown option 'turbo'"), std::string::npos) << bad.error().message;
  auto no_options = open_renderer("software?capacity=1");
  ASSERT_FALSE(no_options);
  EXPECT_EQ(no_options.error().message, "renderer software takes no options (got \"software?capacity=1\")");
}

TEST(VolumeProCli, BackendsDescribesTheBoard) {
  const auto result = test::run_stfx("backends");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("volumepro available"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("capacity 512^3 = 134217728 voxels"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("cut plane"), std::string::npos) << result.output;
}

Image read_png(const std::string& path) {
  auto reader = open_reader(path, {});
  EXPECT_TRUE(reader) << (reader ? "" : reader.error().message);
  if (!reader) return {};
  Frame frame;
  frame.allocate((*reader)->info().format);
  auto got = (*reader)->read(frame);
  EXPECT_TRUE(got && *got);
  return frame.planes[0];
}

TEST(VolumeProCli, ViewRenderAndRunTakeTheBoard) {
  test::ScratchDir dir;
  const std::string clip = test::source_path("tests/data/media/car-detection.mp4");
  const auto view = [&](const std::string& name, const std::string& extra) {
    const auto result = test::run_stfx("view " + clip + " --frames 0:40 -o " + dir.file(name) + " " + extra);
    EXPECT_EQ(result.exit_code, 0) << result.output;
    return read_png(dir.file(name));
  };
  // The default MIP is exact, the default composite and an oblique one close.
  EXPECT_EQ(view("mip-board.png", "--mode mip --renderer volumepro").pixels,
            view("mip-software.png", "--mode mip --renderer software").pixels);
  EXPECT_GE(psnr(view("board.png", "--renderer volumepro"), view("software.png", "--renderer software")), 30.0);
  const std::string oblique = " --azimuth 25 --elevation 15 --size 384x216 --outline";
  EXPECT_GE(psnr(view("oblique-board.png", oblique + " --renderer volumepro"),
                 view("oblique-software.png", oblique + " --renderer software")),
            30.0);
  const auto refused = test::run_stfx("view " + clip + " --frames 0:40 -o " + dir.file("x.png") +
                                      " --renderer 'volumepro?capacity=64x64x64'");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.output.find("exceeds the board's capacity"), std::string::npos) << refused.output;
  // stfx render: planes through the board are the software renderer's (bit-identical PNGs).
  const std::string common = " --frames 0:12 --front '-0.5,-0.5,3.5;1,0,0.02;0,1,0' --interp linear --force -o ";
  const auto software =
      test::run_stfx("render " + clip + common + dir.file("software-plane.png") + " --renderer software");
  ASSERT_EQ(software.exit_code, 0) << software.output;
  const auto board = test::run_stfx("render " + clip + common + dir.file("board-plane.png") + " --renderer volumepro");
  ASSERT_EQ(board.exit_code, 0) << board.output;
  EXPECT_EQ(test::read_file(dir.file("board-plane.png")), test::read_file(dir.file("software-plane.png")));
  // stfx run: a planes piece sampled through the board replays the CPU's frames.
  const std::string piece = dir.file("piece.toml");
  test::write_file(piece, R"(
[source]
spec = "virtual:shapes?size=64x48&fps=30"
[buffer]
frames = 24
[[scene]]
name = "lean"
effect = "planes"
duration = 1
[scene.planes]
front = { age = 8, tilt_x = 12 }
)");
  const std::string run = "run '" + piece + "' --virtual-clock --frames 20 --hash -q --renderer ";
  const auto cpu = test::run_stfx(run + "software");
  ASSERT_EQ(cpu.exit_code, 0) << cpu.output;
  const auto on_board = test::run_stfx(run + "volumepro");
  ASSERT_EQ(on_board.exit_code, 0) << on_board.output;
  EXPECT_EQ(on_board.output, cpu.output);
}

}  // namespace
}  // namespace stfx
