// Segmentation of real footage against hand-labelled boxes (issue 18):
// tests/data/labels/*.boxes were made by looking at the frames (their
// README says how). stfx segment runs from the README's seed box; on each
// labelled frame the mask's bounding box must overlap the labelled box with
// IoU >= 0.7 where the object is wholly inside the picture. Frames where it
// touches the picture's edge are measured and printed: there a few pixels
// of shadow or motion blur move a sliver's box a lot.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "frame_helpers.h"
#include "io/format.h"
#include "test_support.h"

namespace stfx {
namespace {

struct Box {
  int frame = 0;
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
  bool edge = false;
};

std::vector<Box> read_boxes(const std::string& path) {
  std::vector<Box> boxes;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("clip ", 0) == 0 || line.rfind("span ", 0) == 0) continue;
    std::istringstream fields(line);
    Box box;
    std::string edge;
    fields >> box.frame >> box.x >> box.y >> box.width >> box.height >> edge;
    box.edge = edge == "edge";
    boxes.push_back(box);
  }
  return boxes;
}

// The bounding box of a frame's mask (>= 128), IoU with `label`.
double box_iou(const Frame& mask, const Box& label) {
  int x0 = mask.format.width;
  int y0 = mask.format.height;
  int x1 = -1;
  int y1 = -1;
  const int channels = mask.format.model == ColourModel::Yuv420 ? 1 : mask.format.channels();
  for (int y = 0; y < mask.format.height; ++y) {
    for (int x = 0; x < mask.format.width; ++x) {
      if (mask.planes[0].row(y)[x * channels] < 128) continue;
      x0 = std::min(x0, x);
      y0 = std::min(y0, y);
      x1 = std::max(x1, x);
      y1 = std::max(y1, y);
    }
  }
  if (x1 < 0) return 0;
  const int ix = std::max(0, std::min(x1 + 1, label.x + label.width) - std::max(x0, label.x));
  const int iy = std::max(0, std::min(y1 + 1, label.y + label.height) - std::max(y0, label.y));
  const double inter = static_cast<double>(ix) * iy;
  const double either =
      static_cast<double>(x1 + 1 - x0) * (y1 + 1 - y0) + static_cast<double>(label.width) * label.height - inter;
  return inter / either;
}

void check_clip(const std::string& clip, const std::string& options, int first_frame) {
  test::ScratchDir dir;
  const std::string source = std::string(STFX_SOURCE_DIR) + "/tests/data/";
  const std::string mask = dir.file("mask.y4m");
  const auto made = test::run_command(std::string(STFX_CLI) + " segment " + source + "media/" + clip + ".mp4 " +
                                      options + " -o " + mask);
  ASSERT_EQ(made.exit_code, 0) << made.output;
  std::printf("%s", made.output.c_str());
  auto reader = open_reader(mask, {});
  ASSERT_TRUE(reader) << reader.error().message;
  const auto frames = test::read_all(**reader);
  const std::vector<Box> boxes = read_boxes(source + "labels/" + clip + ".boxes");
  int inside = 0;
  for (const Box& box : boxes) {
    const int t = box.frame - first_frame;
    ASSERT_GE(t, 0);
    ASSERT_LT(t, static_cast<int>(frames.size()));
    const double iou = box_iou(frames[static_cast<std::size_t>(t)], box);
    std::printf("%s frame %d%s: IoU %.3f\n", clip.c_str(), box.frame, box.edge ? " (edge)" : "", iou);
    if (box.edge) continue;
    EXPECT_GE(iou, 0.7) << clip << " frame " << box.frame;
    ++inside;
  }
  EXPECT_GE(inside, 8) << "the issue asks for at least 8 labelled frames";
}

TEST(RealSegmentation, TheCarInCarDetection) {
  check_clip("car-detection", "--box 330,130,40,40@81", 0);
}

// She stands at the table for about 100 of the clip's first 300 frames: the
// first plate comes from the empty room before she enters (--plate-frames).
TEST(RealSegmentation, TheFirstPersonInOneByOnePersonDetection) {
  check_clip("one-by-one-person-detection", "--frames 0:300 --plate-frames 0:55 --box 425,150,40,60@120", 0);
}

}  // namespace
}  // namespace stfx
