// The presenters: the offscreen one is a no-op; `stfx run --present window`
// fails with a one-line "window: no display" error without a display, shows
// a window under Xvfb (alone and teed into -o), and quits cleanly (exit 0)
// when Escape is pressed in its window (xdotool); `stfx preview` moves the
// front plane with w and saves the planes with p.
//
// ctest has no display of its own, so the window tests start a private X
// server each with xvfb-run, and skip (naming what is missing) when xvfb-run
// or xdotool is not installed.
#include <gtest/gtest.h>

#include <algorithm>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "core/memory_budget.h"
#include "frame_helpers.h"
#include "geometry/plane_file.h"
#include "geometry/surface_file.h"
#include "gles/gles_renderer.h"
#include "io/format.h"
#include "presenters/presenter.h"
#include "presenters/window_presenter.h"
#include "test_support.h"
#include "xvfb_support.h"

namespace stfx {
namespace {

using namespace xvfb;

std::string run_args(const std::string& extra) {
  return std::string(STFX_CLI) + " run " + test::source_path("config/slit-scan.toml") + " --source " + kShapes +
         " -q " + extra;
}

TEST(Presenter, OffscreenShowsNothingAndNeverQuits) {
  auto presenter = open_presenter("offscreen", {});
  ASSERT_TRUE(presenter) << presenter.error().message;
  EXPECT_STREQ(presenter.value()->name(), "offscreen");
  Frame frame;
  frame.allocate(FrameFormat{4, 2, ColourModel::Rgb});
  EXPECT_TRUE(presenter.value()->present(frame));
  std::vector<InputEvent> events;
  EXPECT_FALSE(presenter.value()->poll_events(&events));
  EXPECT_TRUE(events.empty());
}

TEST(Presenter, UnknownKindIsBadInput) {
  auto presenter = open_presenter("projector", {});
  ASSERT_FALSE(presenter);
  EXPECT_EQ(presenter.error().kind, ErrorKind::BadInput);
  EXPECT_NE(presenter.error().message.find("offscreen or window"), std::string::npos);
}

TEST(WindowPresenter, NoDisplayIsAOneLineError) {
  // SDL would otherwise fall back to its invisible offscreen driver.
  const auto result = test::run_command("env -u DISPLAY -u WAYLAND_DISPLAY -u SDL_VIDEODRIVER " +
                                        run_args("--virtual-clock --frames 5 --present window"));
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find("stfx: window: no display (SDL: "), std::string::npos) << result.output;
  EXPECT_EQ(result.output.find('\n'), result.output.size() - 1) << result.output;
}

TEST(WindowPresenter, FullscreenNeedsAWindow) {
  const auto result = test::run_command(run_args("--virtual-clock --frames 5 --fullscreen"));
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("--fullscreen needs --present window"), std::string::npos) << result.output;
}

TEST(WindowPresenter, RunsInAWindowUnderXvfbAndTeesIntoTheOutput) {
  if (!have("xvfb-run")) GTEST_SKIP() << "xvfb-run not installed (apt-get install xvfb xauth)";
  test::ScratchDir dir;
  const auto result = test::run_command(
      xvfb_run(0) + run_args("--virtual-clock --frames 60 --present window -o " + dir.file("shown-%04d.png")));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  // Every presented frame is also written.
  EXPECT_EQ(dir.entries().size(), 60U);
  EXPECT_TRUE(std::filesystem::exists(dir.file("shown-0059.png")));
}

// The GLES backend's EGL context and SDL's renderer share one thread: SDL
// uses EGL on X11 as well (libglvnd refuses an EGL context beside a GLX one)
// and takes its own context back each frame. The piece runs and tees, and
// the preview's window shows what the software renderer's shows (the MIP
// view and the slice, within the GLES backend's 1).
TEST(WindowPresenter, TheGlesRendererSharesTheThreadWithTheWindow) {
  if (!have("xvfb-run")) GTEST_SKIP() << "xvfb-run not installed (apt-get install xvfb xauth)";
  if (!have("xdotool")) GTEST_SKIP() << "xdotool not installed (apt-get install xdotool)";
  if (!have("ffmpeg")) GTEST_SKIP() << "ffmpeg not installed (its x11grab takes the screenshots)";
  if (auto gles = open_gles_renderer(); !gles) GTEST_SKIP() << "no GLES renderer here: " << gles.error().message;
  test::ScratchDir dir;
  const auto run =
      test::run_command(xvfb_run(6) + run_args("--renderer gles --virtual-clock --frames 20 --present window -o " +
                                               dir.file("gles-%04d.png")));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(std::filesystem::exists(dir.file("gles-0019.png")));
  std::string script = std::string(kWaitForDisplay) + screenshot_function(dir);
  for (const char* renderer : {"software", "gles"}) {
    script += std::string(STFX_CLI) + " preview " + test::source_path("tests/data/media/car-detection.mp4") +
              " --frames 0:20 --renderer " + renderer + " --save-planes " + dir.file(std::string(renderer) + ".plane") +
              " & pid=$!\n" + kFindWindow + "xdotool windowfocus --sync \"$id\"\nshot " +
              dir.file(std::string(renderer) + ".png") + " || { kill $pid; exit 12; }\n" + kSaveAndQuit;
  }
  test::write_file(dir.file("both.sh"), script);
  const auto result = test::run_command(xvfb_run(7, "2048x1024") + "sh " + dir.file("both.sh"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const Frame software = read_png(dir.file("software.png"));
  const Frame gles = read_png(dir.file("gles.png"));
  ASSERT_EQ(software.format, gles.format) << result.output;
  ASSERT_GT(software.format.width, 0);
  int worst = 0;
  std::size_t differing = 0;
  for (std::size_t k = 0; k < software.planes[0].pixels.size(); ++k) {
    const int d = std::abs(software.planes[0].pixels[k] - gles.planes[0].pixels[k]);
    worst = std::max(worst, d);
    differing += d != 0 ? 1 : 0;
  }
  EXPECT_LE(worst, 1) << "the GLES preview's window differs from the software one's";
  EXPECT_LT(differing, software.planes[0].pixels.size() / 20);
}

TEST(WindowPresenter, EscapeInTheWindowEndsTheRunCleanly) {
  if (!have("xvfb-run")) GTEST_SKIP() << "xvfb-run not installed (apt-get install xvfb xauth)";
  if (!have("xdotool")) GTEST_SKIP() << "xdotool not installed (apt-get install xdotool)";
  test::ScratchDir dir;
  // A long real-clock run; the window must exist within 10 s (1.5 s is
  // typical; a loaded CI machine starts slower) and Escape
  // (typed through XTEST after focusing it) must end stfx within 3 s.
  const std::string script = dir.file("escape.sh");
  test::write_file(script, kWaitForDisplay + run_args("--frames 100000 --present window") + " & pid=$!\nsleep 1.5\n" +
                               kFindWindow + R"(xdotool windowfocus --sync "$id"
xdotool key Escape
i=0
while kill -0 $pid 2>/dev/null && [ $i -lt 30 ]; do sleep 0.1; i=$((i + 1)); done
if kill -0 $pid 2>/dev/null; then echo "stfx still running 3 s after Escape"; kill $pid; exit 11; fi
wait $pid
echo "stfx exit $?"
)");
  const auto result = test::run_command(xvfb_run(1) + "sh " + script);
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("stfx exit 0"), std::string::npos) << result.output;
}

TEST(Preview, KeysMoveTheFrontPlaneAndPSavesIt) {
  if (!have("xvfb-run")) GTEST_SKIP() << "xvfb-run not installed (apt-get install xvfb xauth)";
  if (!have("xdotool")) GTEST_SKIP() << "xdotool not installed (apt-get install xdotool)";
  if (!have("ffmpeg")) GTEST_SKIP() << "ffmpeg not installed (its x11grab takes the screenshots)";
  test::ScratchDir dir;
  const std::string start = dir.file("start.plane");
  const std::string saved = dir.file("saved.plane");
  ASSERT_TRUE(write_plane_file(start, {plane_from_axes({-0.5, -0.5, 5}, {1, 0, 0}, {0, 1, 0})}, false));
  const std::string script = dir.file("preview.sh");
  test::write_file(script, std::string(kWaitForDisplay) + STFX_CLI + " preview " +
                               test::source_path("tests/data/media/car-detection.mp4") + " --frames 0:40 --planes " +
                               start + " --save-planes " + saved + " & pid=$!\n" + kFindWindow +
                               R"(xdotool windowfocus --sync "$id"
)" + screenshot_function(dir) + R"(shot )" +
                               dir.file("before.png") +
                               R"( || { kill $pid; exit 12; }
xdotool key w w
shot )" + dir.file("after.png") +
                               " " + dir.file("before.png") + R"( || { kill $pid; exit 13; }
xdotool key h
shot )" + dir.file("hidden.png") +
                               " " + dir.file("after.png") + R"( || { kill $pid; exit 14; }
)" + kSaveAndQuit);
  // The preview's window (view and slice side by side, 2 x 768 wide for
  // this clip) must fit the screen for the slice to be in the screenshots.
  const auto result = test::run_command(xvfb_run(2, "2048x1024") + "sh " + script);
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("stfx exit 0"), std::string::npos) << result.output;
  {
    // The window is still between key presses (each shot waited for two
    // equal grabs; nothing plays before space), so the change on screen is
    // what w w moved: the slice (at the default camera the view looks along
    // t, so the plane's outline does not move).
    const Frame before = read_png(dir.file("before.png"));
    const Frame after = read_png(dir.file("after.png"));
    ASSERT_EQ(before.format, after.format) << result.output;
    ASSERT_GT(before.format.width, 0) << result.output;
    EXPECT_NE(before.planes[0].pixels, after.planes[0].pixels) << "the screen did not change after w w";
    // h hid the help drawn over the view (the window's left half, left of the
    // screen's middle): only pixels there changed.
    const Frame hidden = read_png(dir.file("hidden.png"));
    ASSERT_EQ(hidden.format, after.format);
    const int w = after.format.width;
    const auto channels = static_cast<std::size_t>(after.format.channels());
    int changed = 0;
    int right = 0;
    int min_x = w;
    int max_x = -1;
    for (int y = 0; y < after.format.height; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t at = (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + x) * channels;
        if (std::equal(after.planes[0].pixels.begin() + at, after.planes[0].pixels.begin() + at + channels,
                       hidden.planes[0].pixels.begin() + at))
          continue;
        ++changed;
        if (x >= w / 2) ++right;
        min_x = std::min(min_x, x);
        max_x = std::max(max_x, x);
      }
    }
    EXPECT_GT(changed, 1000) << "h did not hide the help";
    EXPECT_EQ(right, 0) << "h changed the slice: changes from x = " << min_x << " to " << max_x << " of " << w;
  }
  auto planes = read_plane_file(saved);
  ASSERT_TRUE(planes) << planes.error().message << "\n" << result.output;
  ASSERT_FALSE(planes->empty());
  EXPECT_DOUBLE_EQ(planes->front().origin.z, 7.0) << "w w: two frames on from t = 5";
}

// The mouse edits surfaces (thesis 3.2.3): with the default camera the view
// looks along t at the frame, one view pixel per voxel, so a handle at (x,
// y) is under window pixel (x + 0.5, y + 0.5). A right-button drag 20 px up
// pushes the bezier's centre control point 20 frames later; b selects the
// back plane, a left drag moves its top-left corner 10 voxels right (the
// opposite corner stays, the other two move half as far) and a Shift+left
// drag 10 px up pushes its bottom-right corner 10 frames later. p saves.
TEST(Preview, TheMouseDragsControlPointsAndPlaneCornersAndPSavesTheSurfaces) {
  if (!have("xvfb-run")) GTEST_SKIP() << "xvfb-run not installed (apt-get install xvfb xauth)";
  if (!have("xdotool")) GTEST_SKIP() << "xdotool not installed (apt-get install xdotool)";
  if (!have("ffmpeg")) GTEST_SKIP() << "ffmpeg not installed (its x11grab takes the screenshots)";
  test::ScratchDir dir;
  const std::string surfaces = dir.file("start.toml");
  const std::string saved = dir.file("saved.toml");
  test::write_file(surfaces, R"(between = "warp"
[[surface]]
kind = "bezier"
size = [3, 3]
points = [[-0.5, -0.5, 5], [383.5, -0.5, 5], [767.5, -0.5, 5],
          [-0.5, 215.5, 5], [383.5, 215.5, 5], [767.5, 215.5, 5],
          [-0.5, 431.5, 5], [383.5, 431.5, 5], [767.5, 431.5, 5]]
[[surface]]
kind = "plane"
origin = [-0.5, -0.5, 30]
u = [1, 0, 0]
v = [0, 1, 0]
)");
  const std::string script = dir.file("drag.sh");
  test::write_file(script, std::string(kWaitForDisplay) + STFX_CLI + " preview " +
                               test::source_path("tests/data/media/car-detection.mp4") + " --frames 0:40 --surfaces " +
                               surfaces + " --save-surfaces " + saved + " & pid=$!\n" + kFindWindow +
                               R"(xdotool windowfocus --sync "$id"
)" + screenshot_function(dir) + "shot " +
                               dir.file("before.png") + R"( || { kill $pid; exit 12; }
xdotool mousemove --window "$id" 384 216 mousedown 3 mousemove --window "$id" 384 206 mousemove --window "$id" 384 196 mouseup 3
shot )" + dir.file("dragged.png") +
                               " " + dir.file("before.png") + R"( || { kill $pid; exit 13; }
xdotool key b
xdotool mousemove --window "$id" 2 2 mousedown 1 mousemove --window "$id" 7 2 mousemove --window "$id" 12 2 mouseup 1
xdotool mousemove --window "$id" 765 429 keydown shift mousedown 1 mousemove --window "$id" 765 419 mouseup 1 keyup shift
)" + kSaveAndQuit);
  const auto result = test::run_command(xvfb_run(4, "2048x1024") + "sh " + script);
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("stfx: saved 2 surfaces to " + saved), std::string::npos) << result.output;
  {
    // Pushing the centre of the front into the past changed its frame (the
    // window's right half).
    const Frame before = read_png(dir.file("before.png"));
    const Frame dragged = read_png(dir.file("dragged.png"));
    ASSERT_EQ(before.format, dragged.format) << result.output;
    const int w = before.format.width;
    const auto channels = static_cast<std::size_t>(before.format.channels());
    int right = 0;
    for (int y = 0; y < before.format.height; ++y) {
      for (int x = w / 2; x < w; ++x) {
        const std::size_t at = (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + x) * channels;
        right += before.planes[0].pixels[at] != dragged.planes[0].pixels[at] ? 1 : 0;
      }
    }
    EXPECT_GT(right, 1000) << "the slice did not change after the drag";
  }
  MemoryBudget budget(std::uint64_t{1} << 30);
  auto file = read_surface_file(saved, budget);
  ASSERT_TRUE(file) << file.error().message << "\n" << result.output;
  ASSERT_EQ(file->surfaces.size(), 2U);
  EXPECT_EQ(file->between, Between::Warp);
  const auto& front = file->surfaces[0].spline.points;
  ASSERT_EQ(front.size(), 9U);
  for (std::size_t k = 0; k < front.size(); ++k) {
    EXPECT_DOUBLE_EQ(front[k].x, -0.5 + 384.0 * static_cast<double>(k % 3)) << k;
    EXPECT_DOUBLE_EQ(front[k].y, -0.5 + 216.0 * static_cast<double>(k / 3)) << k;
    EXPECT_DOUBLE_EQ(front[k].z, k == 4 ? 25.0 : 5.0) << "control point " << k;
  }
  const Plane& back = file->surfaces[1].plane;
  const glm::dvec3 corner3 = back.origin + 768.0 * back.u + 432.0 * back.v;
  const glm::dvec3 corner1 = back.origin + 768.0 * back.u;
  EXPECT_NEAR(back.origin.x, 9.5, 1e-9);
  EXPECT_NEAR(back.origin.y, -0.5, 1e-9);
  EXPECT_NEAR(back.origin.z, 30.0, 1e-9) << "the corner opposite the Shift drag stays";
  EXPECT_NEAR(corner3.x, 767.5, 1e-9) << "the corner opposite the first drag stays";
  EXPECT_NEAR(corner3.y, 431.5, 1e-9);
  EXPECT_NEAR(corner3.z, 40.0, 1e-9) << "Shift+drag 10 px up: 10 frames later";
  EXPECT_NEAR(corner1.x, 772.5, 1e-9) << "a neighbour moves half as far";
  EXPECT_NEAR(corner1.z, 35.0, 1e-9);
}

// b on a file of one surface makes a copy of it the back; w moves that one
// frame later; p saves both, and an explicit file's slices follow the count
// (the saved file reads back and renders).
TEST(Preview, BOnASingleSurfaceMakesABackAndTheSavedFileStaysValid) {
  if (!have("xvfb-run")) GTEST_SKIP() << "xvfb-run not installed (apt-get install xvfb xauth)";
  if (!have("xdotool")) GTEST_SKIP() << "xdotool not installed (apt-get install xdotool)";
  test::ScratchDir dir;
  const std::string surfaces = dir.file("one.toml");
  const std::string saved = dir.file("two.toml");
  test::write_file(surfaces, R"(between = "explicit"
slices = 1
[[surface]]
kind = "heightfield"
expression = "2 + 4 * u"
t_black = 0
t_white = 1
)");
  const std::string script = dir.file("back.sh");
  test::write_file(script, std::string(kWaitForDisplay) + STFX_CLI + " preview " +
                               test::source_path("tests/data/media/car-detection.mp4") + " --frames 0:12 --surfaces " +
                               surfaces + " --save-surfaces " + saved + " & pid=$!\n" + kFindWindow +
                               R"(xdotool windowfocus --sync "$id"
xdotool key b w
)" + kSaveAndQuit);
  const auto result = test::run_command(xvfb_run(5, "2048x1024") + "sh " + script);
  EXPECT_EQ(result.exit_code, 0) << result.output;
  MemoryBudget budget(std::uint64_t{1} << 30);
  auto file = read_surface_file(saved, budget);
  ASSERT_TRUE(file) << file.error().message << "\n" << result.output;
  ASSERT_EQ(file->surfaces.size(), 2U);
  EXPECT_EQ(file->slices, 2);
  EXPECT_EQ(file->surfaces[0].heightfield.t_black, 0.0);
  EXPECT_EQ(file->surfaces[1].heightfield.t_black, 1.0) << "w moved the back one frame later";
  EXPECT_EQ(file->surfaces[1].heightfield.t_white, 2.0);
  EXPECT_EQ(file->surfaces[1].heightfield.expression, "2 + 4 * u");
  const auto rendered =
      test::run_command(std::string(STFX_CLI) + " render " + test::source_path("tests/data/media/car-detection.mp4") +
                        " --frames 0:12 --surfaces " + saved + " -o " + dir.file("out.y4m"));
  EXPECT_EQ(rendered.exit_code, 0) << rendered.output;
  EXPECT_NE(rendered.output.find("wrote 2 frames"), std::string::npos) << rendered.output;
}

// Bad preview options and a save file that would be overwritten are refused
// (exit 2, one line) before any window opens: no display needed.
TEST(Preview, RefusesMixedOptionsAndAnExistingSaveFileWithoutForce) {
  test::ScratchDir dir;
  const std::string clip = test::source_path("tests/data/media/car-detection.mp4");
  const std::string existing = dir.file("kept.plane");
  test::write_file(existing, "keep me\n");
  const std::string surfaces = dir.file("s.toml");
  test::write_file(surfaces, "[[surface]]\nkind = \"plane\"\n");
  const struct {
    std::string args;
    std::string message;
  } cases[] = {
      {" --planes " + existing + " --surfaces " + surfaces, "--planes and --surfaces: give one of them"},
      {" --save-surfaces x.toml", "--save-surfaces goes with --surfaces"},
      {" --surfaces " + surfaces + " --save-planes x.plane", "--save-planes goes with planes"},
      {" --save-planes " + existing, existing + ": exists; p would overwrite it: give --force"},
      {" --surfaces " + surfaces + " --save-surfaces " + existing, existing + ": exists; p would overwrite it"},
  };
  for (const auto& c : cases) {
    const auto result =
        test::run_command("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(STFX_CLI) + " preview " + clip + c.args);
    EXPECT_EQ(result.exit_code, 2) << c.args << "\n" << result.output;
    EXPECT_NE(result.output.find(c.message), std::string::npos) << c.args << "\n" << result.output;
    EXPECT_EQ(result.output.find('\n'), result.output.size() - 1) << result.output;
  }
  EXPECT_EQ(test::read_file(existing), "keep me\n");
  // With --force the check passes: what stops it here is the missing display.
  const auto forced =
      test::run_command("env -u DISPLAY -u WAYLAND_DISPLAY -u SDL_VIDEODRIVER " + std::string(STFX_CLI) + " preview " +
                        clip + " --frames 0:2 --force --save-planes " + existing);
  EXPECT_EQ(forced.exit_code, 1) << forced.output;
  EXPECT_NE(forced.output.find("window: no display"), std::string::npos) << forced.output;
}

// Without a window manager a window larger than the screen is scaled down to
// fit and centred: never partly off screen (the preview of a 768-wide clip is
// 1536 wide, the screen here 1024).
TEST(Preview, TheWindowFitsTheScreenWithoutAWindowManager) {
  if (!have("xvfb-run")) GTEST_SKIP() << "xvfb-run not installed (apt-get install xvfb xauth)";
  if (!have("xdotool")) GTEST_SKIP() << "xdotool not installed (apt-get install xdotool)";
  test::ScratchDir dir;
  const std::string script = dir.file("fit.sh");
  test::write_file(script, std::string(kWaitForDisplay) + STFX_CLI + " preview " +
                               test::source_path("tests/data/media/car-detection.mp4") + " --frames 0:10 & pid=$!\n" +
                               kFindWindow + R"(sleep 1
xdotool getwindowgeometry --shell "$id"
xdotool windowfocus --sync "$id"
xdotool key Escape
wait $pid
echo "stfx exit $?"
)");
  const auto result = test::run_command(xvfb_run(3, "1024x768") + "sh " + script);
  ASSERT_NE(result.output.find("stfx exit 0"), std::string::npos) << result.output;
  const auto value = [&](const std::string& key) {
    const std::size_t at = result.output.find("\n" + key + "=");
    return at == std::string::npos ? -1 : std::atoi(result.output.c_str() + at + key.size() + 2);
  };
  const int x = value("X");
  const int width = value("WIDTH");
  ASSERT_GT(width, 0) << result.output;
  EXPECT_GE(x, 0) << result.output;
  EXPECT_LE(x + width, 1024) << result.output;
  EXPECT_LE(value("Y") + value("HEIGHT"), 768) << result.output;
}

}  // namespace
}  // namespace stfx
