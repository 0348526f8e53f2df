// stfx render/info/planes end to end: the thesis example, exit codes, one-line
// errors naming the file, no output left behind, --force, threads.
#include <gtest/gtest.h>

#include <filesystem>
#include <ostream>

#include "frame_helpers.h"
#include "io/format.h"
#include "test_support.h"

namespace stfx {
namespace {

namespace fs = std::filesystem;

// Writes `frames` frames of a coordinate pattern as a PNG sequence DIR/%04d.png.
void write_sequence(const std::string& pattern, int w, int h, int frames, ColourModel model = ColourModel::Rgb) {
  const FrameFormat format{w, h, model};
  OutputOptions options;
  options.frame_count = static_cast<std::size_t>(frames);
  auto writer = open_writer(pattern, format, options);
  ASSERT_TRUE(writer) << writer.error().message;
  Frame frame;
  frame.allocate(format);
  for (int t = 0; t < frames; ++t) {
    auto& px = frame.planes[0].pixels;
    for (std::size_t k = 0; k < px.size(); ++k)
      px[k] = static_cast<std::uint8_t>((k * 7 + static_cast<std::size_t>(t) * 13) % 251);
    ASSERT_TRUE((*writer)->write(frame));
  }
  ASSERT_TRUE((*writer)->finish());
}

// The first frame of an image or video file, decoded by our reader.
Frame first_frame(const std::string& path) {
  auto reader = open_reader(path, {});
  EXPECT_TRUE(reader) << (reader ? "" : reader.error().message);
  if (!reader) return {};
  auto frames = test::read_all(**reader);
  EXPECT_FALSE(frames.empty()) << path;
  return frames.empty() ? Frame{} : std::move(frames.front());
}

std::string png(const std::string& dir, int k) {
  char name[32];
  std::snprintf(name, sizeof name, "/%04d.png", k);
  return dir + name;
}

TEST(Cli, MissingOutputFolderIsRefused) {
  test::ScratchDir dir;
  fs::create_directories(dir.path() / "in");
  write_sequence(dir.file("in/%04d.png"), 40, 30, 3);
  const auto result = test::run_stfx("render " + dir.file("in/%04d.png") + " -o " + dir.file("nowhere/%04d.png") +
                                     " --front '-0.5,-0.5,0;1,0,0;0,1,0'");
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("does not exist"), std::string::npos) << result.output;
}

TEST(Cli, ThesisExampleOutputsEqualTheInputFrames) {
  test::ScratchDir dir;
  fs::create_directories(dir.path() / "in");
  fs::create_directories(dir.path() / "out");
  write_sequence(dir.file("in/%04d.png"), 40, 30, 101);
  const auto result = test::run_stfx("render " + dir.file("in/%04d.png") + " -o " + dir.file("out/%04d.png") +
                                     " --planes " + test::source_path("config/effects/thesis-example.plane"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  // Decode both with our reader and compare pixels.
  const int expected[] = {0, 50, 100};
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE("output " + std::to_string(k));
    test::expect_same_pixels(first_frame(png(dir.file("out"), k)), first_frame(png(dir.file("in"), expected[k])));
  }
  EXPECT_FALSE(fs::exists(png(dir.file("out"), 3)));
}

TEST(Cli, ThreadCountGivesIdenticalOutput) {
  test::ScratchDir dir;
  fs::create_directories(dir.path() / "in");
  write_sequence(dir.file("in/%04d.png"), 64, 48, 30);
  const std::string common = "render " + dir.file("in/%04d.png") +
                             " --front '-3.2,1.1,2;0.93,0.11,0.31;-0.05,1.02,0.12' --back '5,0,25;1,0,-0.2;0,1,0.1'"
                             " --slices 17 --interp cubic -o ";
  ASSERT_EQ(test::run_stfx(common + dir.file("one.y4m") + " --threads 1").exit_code, 0);
  ASSERT_EQ(test::run_stfx(common + dir.file("two.y4m") + " --threads 2").exit_code, 0);
  EXPECT_EQ(test::read_file(dir.file("one.y4m")), test::read_file(dir.file("two.y4m")));
  EXPECT_GT(test::read_file(dir.file("one.y4m")).size(), 17u * 64 * 48);
}

TEST(Cli, ExistingOutputIsNeverOverwrittenWithoutForce) {
  test::ScratchDir dir;
  fs::create_directories(dir.path() / "in");
  write_sequence(dir.file("in/%04d.png"), 16, 16, 4);
  test::write_file(dir.file("out.y4m"), "precious");
  const std::string render =
      "render " + dir.file("in/%04d.png") + " --front '-0.5,-0.5,0;1,0,0;0,1,0' -o " + dir.file("out.y4m");
  const auto refused = test::run_stfx(render);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.output.find("out.y4m: exists (use --force to overwrite)"), std::string::npos) << refused.output;
  EXPECT_EQ(test::read_file(dir.file("out.y4m")), "precious");
  const auto forced = test::run_stfx(render + " --force");
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_NE(test::read_file(dir.file("out.y4m")), "precious");
}

struct BadInvocation {
  const char* name;
  const char* setup;  // file name to create with `contents` in the scratch dir, or ""
  const char* contents;
  const char* arguments;    // DIR is replaced by the scratch dir
  const char* expected;     // substring of the one-line error
  const char* setup2 = "";  // a second file, when the case needs two
  const char* contents2 = "";
};

// Names the case in test listings instead of dumping its bytes.
void PrintTo(const BadInvocation& invocation, std::ostream* os) {
  *os << invocation.name;
}

class BadInput : public ::testing::TestWithParam<BadInvocation> {};

std::string replace_dir(std::string text, const std::string& dir) {
  for (std::size_t pos = text.find("DIR"); pos != std::string::npos; pos = text.find("DIR", pos)) {
    text.replace(pos, 3, dir);
  }
  return text;
}

TEST_P(BadInput, ExitsTwoWithOneLineAndLeavesNoOutput) {
  test::ScratchDir dir;
  const BadInvocation& c = GetParam();
  fs::create_directories(dir.path() / "in");
  write_sequence(dir.file("in/%04d.png"), 16, 12, 5);
  if (std::string(c.setup).size() > 0) test::write_file(dir.file(c.setup), c.contents);
  if (std::string(c.setup2).size() > 0) test::write_file(dir.file(c.setup2), c.contents2);
  const auto before = dir.entries();
  const auto result = test::run_stfx(replace_dir(c.arguments, dir.path().string()));
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find(replace_dir(c.expected, dir.path().string())), std::string::npos) << result.output;
  // One line: the message and its newline.
  EXPECT_EQ(std::count(result.output.begin(), result.output.end(), '\n'), 1) << result.output;
  EXPECT_EQ(result.output.rfind("stfx: ", 0), 0u) << result.output;
  EXPECT_EQ(dir.entries(), before) << "something was written";
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadInput,
    ::testing::Values(
        BadInvocation{"plane_missing_field", "bad.plane", "num_planes 1\nstart_plane 0\nnormal 0 0 1\nend_plane 0\n",
                      "render DIR/in/%04d.png -o DIR/out.y4m --planes DIR/bad.plane",
                      "DIR/bad.plane:4: plane 0 (from line 2) has no 'origin' line"},
        BadInvocation{"plane_nan", "bad.plane", "num_planes 1\nstart_plane 0\nnormal 0 0 NaN\n",
                      "render DIR/in/%04d.png -o DIR/out.y4m --planes DIR/bad.plane", "DIR/bad.plane:3: 'NaN'"},
        BadInvocation{"qcif_not_whole", "clip.qcif", "0123456789",
                      "render DIR/clip.qcif -o DIR/out.y --front '0,0,0;1,0,0;0,1,0'",
                      "DIR/clip.qcif: 10 bytes is not a whole number of 176x144"},
        BadInvocation{"y4m_garbage", "clip.y4m", "YUV4MPEG2 W16 H16 F25:1\nFRAME\nshort",
                      "render DIR/clip.y4m -o DIR/out.y4m --front '0,0,0;1,0,0;0,1,0'", "DIR/clip.y4m"},
        BadInvocation{"rawid_mismatch", "vol.rawid", "vol\n3\n1\n16\n16\n4\n1.0\n1.0\n1.0\nraw\n", "info DIR/vol.raw",
                      "vol.raw", "vol.raw", "0123456789"},
        BadInvocation{"writing_qcif", "", "", "render DIR/in/%04d.png -o DIR/out.qcif --front '0,0,0;1,0,0;0,1,0'",
                      "writing standard QCIF is not supported"},
        BadInvocation{"front_not_numbers", "", "", "render DIR/in/%04d.png -o DIR/out.y4m --front '0,0,x;1,0,0;0,1,0'",
                      "--front: '0,0,x;1,0,0;0,1,0' has 'x', not a finite number"},
        BadInvocation{"no_planes", "", "", "render DIR/in/%04d.png -o DIR/out.y4m", "no sampling planes"},
        BadInvocation{"budget", "", "",
                      "render DIR/in/%04d.png -o DIR/out.y4m --front '0,0,0;1,0,0;0,1,0' --memory-budget 1K",
                      "needs 3.7 KiB but the memory budget is 1.0 KiB"},
        BadInvocation{"missing_input", "", "", "info DIR/nothing.mp4", "DIR/nothing.mp4: no such file"},
        BadInvocation{"unknown_option", "", "", "render DIR/in/%04d.png -o DIR/x.y4m --bogus", "--bogus"},
        BadInvocation{"bad_interp", "", "",
                      "render DIR/in/%04d.png -o DIR/x.y4m --front '0,0,0;1,0,0;0,1,0' --interp sinc",
                      "--interp: 'sinc' is not one of nearest, linear, cubic"},
        BadInvocation{"bad_frames", "", "",
                      "render DIR/in/%04d.png -o DIR/x.y4m --front '0,0,0;1,0,0;0,1,0' --frames 5:2",
                      "--frames: '5:2' selects no frames"},
        BadInvocation{"planes_cmd_bad", "bad.plane", "num_planes 2\n", "planes DIR/bad.plane",
                      "DIR/bad.plane:2: num_planes says 2 but the file has 0"}),
    [](const ::testing::TestParamInfo<BadInvocation>& param) { return std::string(param.param.name); });

TEST(Cli, InfoDescribesTheRealClip) {
  const auto result = test::run_stfx("info " + test::source_path("tests/data/media/car-detection.mp4"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("768x432"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("frames:     377"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("fps:        12.5"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("memory:     358.2 MiB"), std::string::npos) << result.output;
}

TEST(Cli, PlanesDescribesEachPlane) {
  const auto result = test::run_stfx("planes " + test::source_path("config/effects/thesis-example.plane"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("3 planes"), std::string::npos);
  EXPECT_NE(result.output.find("a frame-parallel plane at t = 50"), std::string::npos) << result.output;
}

TEST(Cli, YuvInputToSeparatedOutputLosesNothing) {
  test::ScratchDir dir;
  // A QCIF file: 3 frames of 176x144 4:2:0.
  std::string data;
  for (int t = 0; t < 3; ++t) {
    for (int k = 0; k < 176 * 144 + 2 * 88 * 72; ++k) data.push_back(static_cast<char>((k * 3 + t * 17) % 256));
  }
  test::write_file(dir.file("clip.qcif"), data);
  const auto result = test::run_stfx("render " + dir.file("clip.qcif") + " -o " + dir.file("out.y") +
                                     " --front '-0.5,-0.5,0;1,0,0;0,1,0' --mode parallel --slices 3");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const std::string y = test::read_file(dir.file("out.y"));
  const std::string u = test::read_file(dir.file("out.u"));
  const std::string v = test::read_file(dir.file("out.v"));
  const std::size_t ys = 176 * 144;
  const std::size_t cs = 88 * 72;
  ASSERT_EQ(y.size(), 3 * ys);
  ASSERT_EQ(u.size(), 3 * cs);
  for (std::size_t t = 0; t < 3; ++t) {
    const std::size_t base = t * (ys + 2 * cs);
    EXPECT_EQ(y.substr(t * ys, ys), data.substr(base, ys)) << t;
    EXPECT_EQ(u.substr(t * cs, cs), data.substr(base + ys, cs)) << t;
    EXPECT_EQ(v.substr(t * cs, cs), data.substr(base + ys + cs, cs)) << t;
  }
}

TEST(Cli, CrossSectionMatchesFfmpegCropAndTile) {
  if (std::string(STFX_FFMPEG).empty()) GTEST_SKIP() << "ffmpeg is not installed (apt-get install ffmpeg)";
  test::ScratchDir dir;
  fs::create_directories(dir.path() / "frames");
  const std::string ffmpeg = std::string(STFX_FFMPEG) + " -hide_banner -loglevel error -y ";
  // The same decoded frames for both sides: 64 frames of the real clip as PNGs.
  ASSERT_EQ(test::run_command(ffmpeg + "-i " + test::source_path("tests/data/media/car-detection.mp4") +
                              " -frames:v 64 " + dir.file("frames/%04d.png"))
                .exit_code,
            0);
  constexpr int kX = 400;
  ASSERT_EQ(test::run_command(ffmpeg + "-start_number 1 -i " + dir.file("frames/%04d.png") + " -vf crop=1:ih:" +
                              std::to_string(kX) + ":0,tile=64x1 -frames:v 1 " + dir.file("tile.png"))
                .exit_code,
            0);
  // x-t cross-section: output column k = column kX of frame k.
  const auto result = test::run_stfx("render " + dir.file("frames/%04d.png") + " -o " + dir.file("ours.png") +
                                     " --front '" + std::to_string(kX) + ",-0.5,-0.5;0,0,1;0,1,0' --size 64x432");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  test::expect_same_pixels(first_frame(dir.file("ours.png")), first_frame(dir.file("tile.png")));
}

}  // namespace
}  // namespace stfx
