// stfx view end to end: a PNG of --size from the bundled clip (through
// `--renderer auto`: gles where EGL works), the front plane image, --force,
// gles against software, and bad options exiting 2 with one line.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>

#include "frame_helpers.h"
#include "gles/gles_renderer.h"
#include "io/format.h"
#include "test_support.h"

namespace stfx {
namespace {

namespace fs = std::filesystem;

const std::string kClip = "tests/data/media/car-detection.mp4";

Frame read_png(const std::string& path) {
  auto reader = open_reader(path, {});
  EXPECT_TRUE(reader) << (reader ? "" : reader.error().message);
  if (!reader) return {};
  auto frames = test::read_all(**reader);
  EXPECT_EQ(frames.size(), 1u);
  return frames.empty() ? Frame{} : std::move(frames.front());
}

std::string view_args(const std::string& out, const std::string& extra) {
  return "view " + test::source_path(kClip) + " --frames 0:30 -o " + out + " " + extra;
}

TEST(CliView, WritesAPngOfTheGivenSize) {
  test::ScratchDir dir;
  const auto result = test::run_stfx(view_args(dir.file("view.png"), "--size 96x64 --azimuth 30 --outline"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const Frame frame = read_png(dir.file("view.png"));
  EXPECT_EQ(frame.format, (FrameFormat{96, 64, ColourModel::Rgb}));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"view.png"});  // nothing temporary left
}

// Three grey frames whose meaning each mode must show, looked at along t with
// the default orthographic camera at the frame size: t = 0 all 50, t = 1 the
// left half 200 (the right 50), t = 2 all 100.
std::string write_three_frames(const test::ScratchDir& dir) {
  const std::string pattern = dir.file("in/%04d.png");
  fs::create_directories(dir.path() / "in");
  OutputOptions options;
  options.frame_count = 3;
  auto writer = open_writer(pattern, {32, 24, ColourModel::Grey}, options);
  EXPECT_TRUE(writer);
  for (int t = 0; t < 3; ++t) {
    Frame frame;
    frame.allocate({32, 24, ColourModel::Grey});
    for (int y = 0; y < 24; ++y) {
      for (int x = 0; x < 32; ++x) frame.planes[0].row(y)[x] = t == 0 ? 50 : t == 2 ? 100 : (x < 16 ? 200 : 50);
    }
    EXPECT_TRUE((*writer)->write(frame));
  }
  EXPECT_TRUE((*writer)->finish());
  return pattern;
}

// The grey level of the view at (x, y), with R = G = B checked.
int grey_at(const Frame& view, int x, int y) {
  const std::uint8_t* p = view.planes[0].row(y) + 3 * x;
  EXPECT_EQ(p[0], p[1]);
  EXPECT_EQ(p[1], p[2]);
  return p[0];
}

TEST(CliView, EveryModeShowsWhatItMeans) {
  test::ScratchDir dir;
  const std::string input = write_three_frames(dir);
  const auto view = [&](const std::string& mode, const std::string& extra) {
    const std::string out = dir.file(mode + ".png");
    const auto result =
        test::run_stfx("view " + input + " -o " + out + " --renderer software --mode " + mode + " " + extra);
    EXPECT_EQ(result.exit_code, 0) << mode << ": " << result.output;
    return read_png(out);
  };
  // MIP: the largest value along each ray; MinIP: the smallest.
  const Frame mip = view("mip", "");
  ASSERT_EQ(mip.format, (FrameFormat{32, 24, ColourModel::Rgb}));
  const Frame minip = view("minip", "");
  for (const int y : {0, 11, 23}) {
    for (const int x : {0, 15, 16, 31}) {
      EXPECT_EQ(grey_at(mip, x, y), x < 16 ? 200 : 100) << "mip at " << x << "," << y;
      EXPECT_EQ(grey_at(minip, x, y), 50) << "minip at " << x << "," << y;
    }
  }
  // Iso at 150: a surface only where a ray meets a voxel of 150 or more (the
  // left half); elsewhere the background.
  const Frame iso = view("iso", "--iso 150");
  EXPECT_GT(grey_at(iso, 8, 12), 0);
  EXPECT_EQ(grey_at(iso, 24, 12), 0);
  // Composite: the left half's rays cross brighter voxels.
  const Frame composite = view("composite", "");
  EXPECT_GT(grey_at(composite, 8, 12), grey_at(composite, 24, 12));
  EXPECT_GT(grey_at(composite, 24, 12), 0);
  // A threshold that leaves out the left half's 200 makes its MIP the 100s.
  const Frame capped = view("mip", "--threshold-max 150 --force");
  EXPECT_EQ(grey_at(capped, 8, 12), 100);
  // The other cameras and colour still run on real footage.
  for (const char* mode : {"composite", "mip", "minip", "iso"}) {
    const auto result = test::run_stfx(view_args(
        dir.file(std::string("real-") + mode + ".png"),
        std::string("--size 64x48 --perspective --color --mode ") + mode + " --threshold-min 10 --renderer software"));
    EXPECT_EQ(result.exit_code, 0) << mode << ": " << result.output;
  }
}

TEST(CliView, FrontPlaneImageIsTheResampledFrontPlane) {
  test::ScratchDir dir;
  const auto result = test::run_stfx(view_args(
      dir.file("view.png"), "--size 80x60 --planes " + test::source_path("config/effects/thesis-example.plane") +
                                " --front-plane-image " + dir.file("front.png")));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const Frame front = read_png(dir.file("front.png"));
  EXPECT_EQ(front.format, (FrameFormat{768, 432, ColourModel::Rgb}));
}

// Pixels of exactly one colour in an RGB frame.
std::size_t pixels_of_colour(const Frame& f, std::array<std::uint8_t, 3> colour) {
  std::size_t n = 0;
  const auto& p = f.planes[0].pixels;
  for (std::size_t k = 0; k + 2 < p.size(); k += 3)
    n += p[k] == colour[0] && p[k + 1] == colour[1] && p[k + 2] == colour[2];
  return n;
}

TEST(CliView, SurfacesAreDrawnAsWireframesInsideTheVolume) {
  // A heightfield from the first frames to the last across x, and a bezier
  // in front: their wireframes in the first two overlay colours.
  test::ScratchDir dir;
  test::write_file(dir.file("s.toml"), R"(between = "explicit"
[[surface]]
kind = "heightfield"
expression = "u"
t_black = 0
t_white = 29
[[surface]]
kind = "bezier"
size = [2, 2]
points = [[-0.5, -0.5, 3], [767.5, -0.5, 3], [-0.5, 431.5, 20], [767.5, 431.5, 20]]
)");
  const std::string with = dir.file("with.png");
  const std::string without = dir.file("without.png");
  const auto a = test::run_stfx(view_args(with,
                                          "--renderer software --size 192x108 --azimuth 30 --elevation 20 "
                                          "--surfaces " +
                                              dir.file("s.toml")));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(
      test::run_stfx(view_args(without, "--renderer software --size 192x108 --azimuth 30 --elevation 20")).exit_code,
      0);
  const Frame drawn = read_png(with);
  const Frame plain = read_png(without);
  EXPECT_GT(pixels_of_colour(drawn, {255, 220, 0}), 500U) << "the heightfield's lines";
  EXPECT_GT(pixels_of_colour(drawn, {0, 220, 255}), 500U) << "the bezier's lines";
  EXPECT_LT(pixels_of_colour(plain, {255, 220, 0}), 20U);
  // A bad surface file: exit 2 with its place, and no view written.
  test::write_file(dir.file("bad.toml"), "[[surface]]\nkind = \"torus\"\n");
  const std::string refused = dir.file("refused.png");
  const auto bad = test::run_stfx(view_args(refused, "--surfaces " + dir.file("bad.toml")));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("bad.toml:2:8: surface[0].kind"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(refused));
}

TEST(CliView, ForceRules) {
  test::ScratchDir dir;
  const std::string out = dir.file("view.png");
  ASSERT_EQ(test::run_stfx(view_args(out, "--size 40x30")).exit_code, 0);
  const std::string before = test::read_file(out);
  const auto refused = test::run_stfx(view_args(out, "--size 40x30 --mode mip"));
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("--force"), std::string::npos) << refused.output;
  EXPECT_EQ(test::read_file(out), before);
  const auto forced = test::run_stfx(view_args(out, "--size 40x30 --mode mip --force"));
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_NE(test::read_file(out), before);
}

TEST(CliView, BadOptionsExitTwo) {
  test::ScratchDir dir;
  const std::string out = dir.file("view.png");
  const char* bad[] = {"--mode volume",
                       "--size 0x10",
                       "--zoom -1",
                       "--renderer vulkan",
                       "--frames 5:5",
                       "--step 0",
                       "--no-such-option",
                       "--azimuth north",
                       "--front-plane-image " /* needs --planes */ "x.png",
                       "--planes /nonexistent.plane"};
  for (const char* option : bad) {
    const auto result = test::run_stfx(view_args(out, option));
    EXPECT_EQ(result.exit_code, 2) << option << ": " << result.output;
    EXPECT_NE(result.output.find("stfx: "), std::string::npos) << option;
    EXPECT_FALSE(fs::exists(out)) << option;
  }
}

// Where EGL works, `--renderer gles` renders what `--renderer software` does
// (within 35 dB: float rays on the GPU, double setup on the CPU; the overlays
// are drawn by the same CPU code); elsewhere it fails with the reason.
TEST(CliView, GlesViewsMatchSoftware) {
  test::ScratchDir dir;
  const bool have_gles = static_cast<bool>(open_gles_renderer());
  for (const char* mode : {"composite", "mip", "iso"}) {
    SCOPED_TRACE(mode);
    const std::string options =
        std::string("--size 96x64 --azimuth 30 --elevation 20 --outline --color --mode ") + mode;
    const std::string gles_png = dir.file(std::string("gles-") + mode + ".png");
    const auto gles = test::run_stfx(view_args(gles_png, options + " --renderer gles"));
    if (!have_gles) {
      EXPECT_NE(gles.exit_code, 0) << gles.output;
      EXPECT_NE(gles.output.find("stfx: "), std::string::npos) << gles.output;
      continue;
    }
    ASSERT_EQ(gles.exit_code, 0) << gles.output;
    const std::string software_png = dir.file(std::string("software-") + mode + ".png");
    const auto software = test::run_stfx(view_args(software_png, options + " --renderer software"));
    ASSERT_EQ(software.exit_code, 0) << software.output;
    const Frame a = read_png(gles_png);
    const Frame b = read_png(software_png);
    ASSERT_EQ(a.format, b.format);
    double sum = 0;
    const auto& pa = a.planes[0].pixels;
    const auto& pb = b.planes[0].pixels;
    for (std::size_t k = 0; k < pa.size(); ++k) {
      const double d = static_cast<double>(pa[k]) - static_cast<double>(pb[k]);
      sum += d * d;
    }
    const double mse = sum / static_cast<double>(pa.size());
    EXPECT_TRUE(mse == 0 || 10 * std::log10(255.0 * 255.0 / mse) >= 35) << "mse " << mse;
  }
}

}  // namespace
}  // namespace stfx
