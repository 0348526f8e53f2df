// stfx segment on a synthetic clip with ground truth (a PNG sequence from a
// fixed camera: a textured square crossing a textured background): the
// written mask follows the square (IoU >= 0.9 where it is visible); bad
// seeds (outside the frame, on the still background, past the end) and an
// existing output without --force are exit 2 with the reason, one line.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "frame_helpers.h"
#include "io/format.h"
#include "test_support.h"

namespace stfx {
namespace {

constexpr int kW = 96;
constexpr int kH = 48;
constexpr int kFrames = 30;

int left(int t) {
  return 10 + 2 * t;
}
bool in_square(int x, int y, int t) {
  return x >= left(t) && x < left(t) + 20 && y >= 10 && y < 30;
}

// The clip as grey PNGs; returns the sequence's pattern.
std::string write_clip(const test::ScratchDir& dir) {
  return test::write_grey_clip(dir.file("in-%04d.png"), kW, kH, kFrames, [](int x, int y, int t) {
    return in_square(x, y, t) ? 200 + (x - left(t) + y) % 40 : 50 + (x * 7 + y * 3) % 30;
  });
}

TEST(CliSegment, TheWrittenMaskFollowsTheBoxedObject) {
  test::ScratchDir dir;
  const std::string clip = write_clip(dir);
  const std::string mask = dir.file("mask-%04d.png");
  const auto result =
      test::run_command(std::string(STFX_CLI) + " segment " + clip + " --box '42,14,12,12@15' -o " + mask);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("stfx: wrote the object's mask (frames 0..29 of 30, camera fixed)"), std::string::npos)
      << result.output;
  auto reader = open_reader(mask, {});
  ASSERT_TRUE(reader) << reader.error().message;
  const auto frames = test::read_all(**reader);
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
  for (int t = 0; t < kFrames; ++t) {
    const Frame& f = frames[static_cast<std::size_t>(t)];
    ASSERT_EQ(f.format.width, kW);
    const int channels = f.format.channels();
    int both = 0;
    int either = 0;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const bool got = f.planes[0].row(y)[x * channels] >= 128;
        const bool truth = in_square(x, y, t);
        both += got && truth ? 1 : 0;
        either += got || truth ? 1 : 0;
      }
    }
    EXPECT_GE(static_cast<double>(both) / either, 0.9) << "frame " << t;
  }
}

TEST(CliSegment, ASeedsFileChoosesTheObjectAsTheOptionsDo) {
  test::ScratchDir dir;
  const std::string clip = write_clip(dir);
  const std::string seeds = dir.file("square.seeds");
  test::write_file(seeds, "# made by hand\n\n  --box 42,14,12,12@15  \r\n--exclude-point 5,5@1\n");
  const auto from_file = test::run_command(std::string(STFX_CLI) + " segment " + clip + " --seeds " + seeds + " -o " +
                                           dir.file("file.raw"));
  ASSERT_EQ(from_file.exit_code, 0) << from_file.output;
  const auto from_options =
      test::run_command(std::string(STFX_CLI) + " segment " + clip +
                        " --box '42,14,12,12@15' --exclude-point '5,5@1' -o " + dir.file("opt.raw"));
  ASSERT_EQ(from_options.exit_code, 0) << from_options.output;
  const std::string mask = test::read_file(dir.file("file.raw"));
  EXPECT_GT(std::count(mask.begin(), mask.end(), '\xff'), 12 * 12 * 20) << "the square, in most frames";
  EXPECT_EQ(mask, test::read_file(dir.file("opt.raw")));
}

TEST(CliSegment, BadSeedsAndAnExistingOutputAreExit2WithTheReason) {
  test::ScratchDir dir;
  const std::string clip = write_clip(dir);
  const std::string kept = dir.file("kept.y4m");
  test::write_file(kept, "keep me\n");
  const std::string bad_line = dir.file("bad-line.seeds");
  test::write_file(bad_line, "--box 42,14,12,12@15\n--box 1,2@3\n");
  const std::string bad_option = dir.file("bad-option.seeds");
  test::write_file(bad_option, "# ok\nbox 42,14,12,12@15\n");
  const std::string only_excluded = dir.file("excluded.seeds");
  test::write_file(only_excluded, "--exclude-box 1,1,4,4@2\n");
  const struct {
    std::string args;
    std::string message;
  } cases[] = {
      {"--box '90,14,12,12@15' -o " + dir.file("a.y4m"),
       "--box '90,14,12,12@15': the box reaches outside the 96x48 frame"},
      {"--point '5,44@15' -o " + dir.file("b.y4m"), "--point '5,44@15': touches nothing that moves"},
      {"--point '45,20@30' -o " + dir.file("c.y4m"), "--point '45,20@30': frame 30 is past the end"},
      {"--box '4,4,x,4@3' -o " + dir.file("d.y4m"), "--box '4,4,x,4@3': expected x,y,w,h@t"},
      {"-o " + dir.file("e.y4m"), "no object chosen"},
      {"--exclude-point '5,5@1' -o " + dir.file("f.y4m"), "no object chosen"},
      {"--box '42,14,12,12@15' -o " + kept, "exists"},
      {"--box '42,14,12,12@15' --plate-frames 10:5 -o " + dir.file("g.y4m"),
       "--plate-frames: '10:5' selects no frames"},
      {"--box '42,14,12,12@15' --plate-frames 0:99 -o " + dir.file("h.y4m"), "--plate-frames 0:99: must be frames"},
      {"--box '42,14,12,12@15' --plate-frames x -o " + dir.file("i.y4m"), "--plate-frames: "},
      {"--box '42,14,12,12@15' --shadows none -o " + dir.file("j.y4m"), "--shadows: 'none' is not one of"},
      {"--box '42,14,12,12@15' --camera tripod -o " + dir.file("k.y4m"), "--camera: 'tripod' is not one of"},
      {"--seeds " + bad_line + " -o " + dir.file("l.y4m"), bad_line + ":2: --box '1,2@3': expected x,y,w,h@t"},
      {"--seeds " + bad_option + " -o " + dir.file("m.y4m"),
       bad_option + ":2: 'box' is not a seed (expected --box, --point, --exclude-box or --exclude-point"},
      {"--seeds " + only_excluded + " -o " + dir.file("n.y4m"), "or a --box or --point line in " + only_excluded},
      {"--seeds " + dir.file("missing.seeds") + " -o " + dir.file("o.y4m"), "missing.seeds: no such file"},
      {"--seeds " + dir.path().string() + " -o " + dir.file("p.y4m"), "is a folder"},
  };
  for (const auto& c : cases) {
    const auto result = test::run_command(std::string(STFX_CLI) + " segment " + clip + " " + c.args);
    EXPECT_EQ(result.exit_code, 2) << c.args << "\n" << result.output;
    EXPECT_NE(result.output.find(c.message), std::string::npos) << c.args << "\n" << result.output;
    EXPECT_EQ(result.output.find('\n'), result.output.size() - 1) << result.output;
  }
  EXPECT_EQ(test::read_file(kept), "keep me\n");
  for (const char* name : {"a.y4m", "b.y4m", "c.y4m", "g.y4m", "h.y4m", "i.y4m", "l.y4m", "m.y4m", "n.y4m"})
    EXPECT_FALSE(std::filesystem::exists(dir.file(name))) << name;
}

}  // namespace
}  // namespace stfx
