// Choosing an object in `stfx preview` with the mouse (issue 18): boxes
// dragged on the right half while it shows a frame become seeds, printed
// and saved by p, and `stfx segment --seeds` finds the car from the box
// drawn round it. Runs under Xvfb with xdotool; skips (with the reason)
// where they are not installed.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <string>

#include "segment/seeds.h"
#include "test_support.h"
#include "xvfb_support.h"

namespace stfx {
namespace {

using namespace xvfb;

// The longest run of pure `r, g, b` pixels down any column of an RGB frame.
int longest_vertical_run(const Frame& frame, int r, int g, int b) {
  int best = 0;
  const int w = frame.format.width;
  for (int x = 0; x < w; ++x) {
    int run = 0;
    for (int y = 0; y < frame.format.height; ++y) {
      const std::uint8_t* p = frame.planes[0].pixels.data() + (static_cast<std::size_t>(y) * w + x) * 3;
      run = (p[0] == r && p[1] == g && p[2] == b) ? run + 1 : 0;
      best = std::max(best, run);
    }
  }
  return best;
}

// The box of a mask frame's pixels >= 128 (x0, y0, x1, y1 inclusive).
std::array<int, 4> mask_box(const Frame& mask) {
  std::array<int, 4> box{mask.format.width, mask.format.height, -1, -1};
  const int channels = mask.format.channels();
  for (int y = 0; y < mask.format.height; ++y) {
    for (int x = 0; x < mask.format.width; ++x) {
      if (mask.planes[0].pixels[(static_cast<std::size_t>(y) * mask.format.width + x) * channels] < 128) continue;
      box = {std::min(box[0], x), std::min(box[1], y), std::max(box[2], x), std::max(box[3], y)};
    }
  }
  return box;
}

TEST(PreviewSeeds, ABoxDraggedRoundTheCarOnAFrameSegmentsIt) {
  if (!have("xvfb-run")) GTEST_SKIP() << "xvfb-run not installed (apt-get install xvfb xauth)";
  if (!have("xdotool")) GTEST_SKIP() << "xdotool not installed (apt-get install xdotool)";
  if (!have("ffmpeg")) GTEST_SKIP() << "ffmpeg not installed (its x11grab takes the screenshots)";
  test::ScratchDir dir;
  const std::string clip = test::source_path("tests/data/media/car-detection.mp4");
  const std::string seeds = dir.file("car.seeds");
  const std::string script = dir.file("box.sh");
  // Frames 0..159: the plane starts at the middle, frame 80 (where the
  // hand-labelled car box is 268 72 167 261; the clean plate needs the
  // frames round the car's passage). The window is 2 x 768 wide: the right
  // half starts at x = 768.
  const std::string log = dir.file("preview.log");
  // The screenshot is taken once stfx has taken the last event (its line in
  // the log) and had 3 s to redraw: a slow build (the sanitizers) redraws
  // long after the pointer moved, and the pointer alone changes the screen.
  test::write_file(script, std::string(kWaitForDisplay) + STFX_CLI + " preview " + clip +
                               " --frames 0:160 --save-planes " + dir.file("p.plane") + " --save-seeds " + seeds +
                               " 2> " + log + " & pid=$!\n" + kFindWindow + R"(xdotool windowfocus --sync "$id"
)" + screenshot_function(dir) + "shot " +
                               dir.file("before.png") + R"( || { kill $pid; exit 12; }
xdotool mousemove --window "$id" 1036 72 mousedown 1 mousemove --window "$id" 1100 200 mousemove --window "$id" 1202 332 mouseup 1
xdotool mousemove --window "$id" 800 10 keydown shift mousedown 1 mousemove --window "$id" 815 25 mousemove --window "$id" 830 40 mouseup 1 keyup shift
xdotool mousemove --window "$id" 900 300 mousedown 1 mousemove --window "$id" 950 350 mouseup 1
xdotool mousemove --window "$id" 1300 300 mousedown 1 mouseup 1
xdotool key u h
i=0; until grep -q "took the last box back" )" +
                               log + R"( || [ $i -ge 300 ]; do sleep 0.2; i=$((i + 1)); done
sleep 3
shot )" + dir.file("boxed.png") +
                               " " + dir.file("before.png") + " || { kill $pid; exit 13; }\n" + kSaveAndQuit + "cat " +
                               log + "\n");
  const auto result = test::run_command(xvfb_run(0, "2048x1024") + "sh " + script);
  ASSERT_NE(result.output.find("stfx exit 0"), std::string::npos) << result.output;
  // Each box is printed as segment's option as it is made; the click made none.
  EXPECT_NE(result.output.find("stfx: --box '268,72,167,261@80'"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("stfx: --exclude-box '32,10,31,31@80'"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("stfx: --box '132,300,51,51@80'"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("took the last box back (2 left)"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("saved 2 seeds to " + seeds), std::string::npos) << result.output;
  // Drawn over the frame: the car's box in green (its sides 261 pixels), the
  // excluded one in red (31).
  const Frame boxed = read_png(dir.file("boxed.png"));
  EXPECT_EQ(longest_vertical_run(boxed, 0, 255, 0), 261);
  EXPECT_EQ(longest_vertical_run(boxed, 255, 0, 0), 31);

  auto parsed = parse_seeds_file(seeds, test::read_file(seeds));
  ASSERT_TRUE(parsed) << parsed.error().message;
  ASSERT_EQ(parsed->size(), 2U);
  EXPECT_TRUE((*parsed)[0].positive);
  EXPECT_EQ((*parsed)[0].x, 268);
  EXPECT_EQ((*parsed)[0].height, 261);
  EXPECT_FALSE((*parsed)[1].positive);

  // The saved seeds choose the car: its mask at frame 80 has the labelled box.
  const auto segmented = test::run_command(std::string(STFX_CLI) + " segment " + clip + " --frames 0:160 --seeds " +
                                           seeds + " -o " + dir.file("m%04d.png"));
  ASSERT_EQ(segmented.exit_code, 0) << segmented.output;
  const auto box = mask_box(read_png(dir.file("m0080.png")));
  const int ix = std::max(0, std::min(box[2], 268 + 166) - std::max(box[0], 268) + 1);
  const int iy = std::max(0, std::min(box[3], 72 + 260) - std::max(box[1], 72) + 1);
  const double inter = static_cast<double>(ix) * iy;
  const double uni = 167.0 * 261.0 + static_cast<double>(box[2] - box[0] + 1) * (box[3] - box[1] + 1) - inter;
  EXPECT_GE(inter / uni, 0.8) << "mask box " << box[0] << "," << box[1] << " - " << box[2] << "," << box[3];
}

TEST(PreviewSeeds, ABoxOffAFrameIsRefusedWithTheReason) {
  if (!have("xvfb-run")) GTEST_SKIP() << "xvfb-run not installed (apt-get install xvfb xauth)";
  if (!have("xdotool")) GTEST_SKIP() << "xdotool not installed (apt-get install xdotool)";
  test::ScratchDir dir;
  const std::string seeds = dir.file("none.seeds");
  const std::string script = dir.file("tilted.sh");
  // a tilts the plane: the right half is no frame any more.
  test::write_file(script, std::string(kWaitForDisplay) + STFX_CLI + " preview " +
                               test::source_path("tests/data/media/car-detection.mp4") +
                               " --frames 0:10 --save-planes " + dir.file("p.plane") + " --save-seeds " + seeds +
                               " & pid=$!\n" + kFindWindow +
                               R"(xdotool windowfocus --sync "$id"
xdotool key a
sleep 0.5
xdotool mousemove --window "$id" 900 100 mousedown 1 mousemove --window "$id" 950 150 mouseup 1
sleep 0.5
)" + kSaveAndQuit);
  const auto result = test::run_command(xvfb_run(1, "2048x1024") + "sh " + script);
  ASSERT_NE(result.output.find("stfx exit 0"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("a box needs the right half to show one whole frame"), std::string::npos)
      << result.output;
  EXPECT_EQ(result.output.find("--box '"), std::string::npos) << result.output;
  EXPECT_FALSE(std::filesystem::exists(seeds)) << "no box: no seeds file";
}

}  // namespace
}  // namespace stfx
