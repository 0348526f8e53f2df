// stfx render --object MASK --object-effect EFFECT on a synthetic clip
// from a fixed camera (PNG frames: a textured square crossing a textured
// background), its mask made by stfx segment from a box: the output keeps
// the input's frames, the effect's physics hold (standstill: the square's
// frame-15 pixels stay at its frame-15 place, its current place shows the
// background, the rest is the input), also for a YUV (.y4m) clip on its
// luma; and every bad argument, mask or effect is exit 2 with one line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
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
constexpr int kSide = 16;

int left(int t) {
  return 6 + 2 * t;
}
bool in_square(int x, int y, int t) {
  return x >= left(t) && x < left(t) + kSide && y >= 12 && y < 12 + kSide;
}
// Two pixels or more inside the square.
bool deep_in_square(int x, int y, int t) {
  return x >= left(t) + 2 && x < left(t) + kSide - 2 && y >= 14 && y < 10 + kSide;
}
// More than `margin` pixels away from the square at t.
bool far_from(int x, int y, int t, int margin) {
  return x < left(t) - margin || x >= left(t) + kSide + margin || y < 12 - margin || y >= 12 + kSide + margin;
}
std::uint8_t background(int x, int y) {
  return static_cast<std::uint8_t>(40 + (x * 7 + y * 13) % 50);
}
std::uint8_t square(int x, int y, int t) {
  return static_cast<std::uint8_t>(170 + t + (x - left(t) + 2 * y) % 40);
}
std::uint8_t truth(int x, int y, int t) {
  return in_square(x, y, t) ? square(x, y, t) : background(x, y);
}

std::string write_clip(const test::ScratchDir& dir) {
  return test::write_grey_clip(dir.file("in-%04d.png"), kW, kH, kFrames, truth);
}

std::string segment(const test::ScratchDir& dir, const std::string& clip) {
  const std::string mask = dir.file("mask.y4m");
  const auto made = test::run_command(std::string(STFX_CLI) + " segment " + clip + " --box '40,16,8,8@15' -o " + mask);
  EXPECT_EQ(made.exit_code, 0) << made.output;
  return mask;
}

// Standstill@15's physics on the first (grey or luma) channel of `frames`,
// against the input's frames as read (a YUV clip's luma is in video range).
void check_standstill(const std::vector<Frame>& input, const std::vector<Frame>& frames, int first_frozen = 15) {
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
  ASSERT_EQ(input.size(), static_cast<std::size_t>(kFrames));
  const auto in = [&](int x, int y, int t) {
    const Frame& f = input[static_cast<std::size_t>(t)];
    return static_cast<int>(f.planes[0].row(y)[x * (f.format.model == ColourModel::Yuv420 ? 1 : f.format.channels())]);
  };
  // The background, from a frame the square is far from.
  const auto background_at = [&](int x, int y) { return in(x, y, far_from(x, y, 0, 0) ? 0 : kFrames - 1); };
  int copies = 0;
  int plate = 0;
  int untouched = 0;
  for (int k = first_frozen; k < kFrames; ++k) {
    const Frame& f = frames[static_cast<std::size_t>(k)];
    const int channels = f.format.model == ColourModel::Yuv420 ? 1 : f.format.channels();
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const int got = f.planes[0].row(y)[x * channels];
        if (deep_in_square(x, y, 15)) {
          ASSERT_NEAR(got, in(x, y, 15), 2) << "frozen (" << x << ", " << y << ") of " << k;
          ++copies;
        } else if (in_square(x, y, k) && far_from(x, y, 15, 3)) {
          ASSERT_NEAR(got, background_at(x, y), 3) << "plate (" << x << ", " << y << ") of " << k;
          ++plate;
        } else if (far_from(x, y, 15, 4) && far_from(x, y, k, 4)) {
          ASSERT_EQ(got, in(x, y, k)) << "untouched (" << x << ", " << y << ") of " << k;
          ++untouched;
        }
      }
    }
  }
  EXPECT_GT(copies, 0);
  EXPECT_GT(plate, 0);
  EXPECT_GT(untouched, 0);
}

TEST(CliObjectEffects, StandstillFreezesTheSegmentedObjectAndTheRestPlaysOn) {
  test::ScratchDir dir;
  const std::string clip = write_clip(dir);
  const std::string mask = segment(dir, clip);
  const std::string out = dir.file("out-%04d.png");
  const auto result = test::run_command(std::string(STFX_CLI) + " render " + clip + " --object " + mask +
                                        " --object-effect standstill@15 -o " + out);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("standstill@15 on the object in frames 0..29, camera fixed"), std::string::npos)
      << result.output;
  auto reader = open_reader(out, {});
  ASSERT_TRUE(reader) << reader.error().message;
  auto input = open_reader(clip, {});
  ASSERT_TRUE(input) << input.error().message;
  check_standstill(test::read_all(**input), test::read_all(**reader));
  // Before frame 15 the clip plays unchanged.
  auto again = open_reader(out, {});
  const auto frames = test::read_all(**again);
  for (int k = 0; k < 15; ++k) {
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        ASSERT_EQ(frames[static_cast<std::size_t>(k)].planes[0].row(y)[x], truth(x, y, k)) << k;
      }
    }
  }
}

TEST(CliObjectEffects, AYuvClipIsComposedPlaneByPlane) {
  if (std::string(STFX_FFMPEG).empty()) GTEST_SKIP() << "ffmpeg is not installed (it makes the YUV clip)";
  test::ScratchDir dir;
  const std::string pngs = write_clip(dir);
  const std::string clip = dir.file("in.y4m");
  const auto converted =
      test::run_command(std::string(STFX_FFMPEG) + " -v error -i " + pngs + " -pix_fmt yuv420p " + clip);
  ASSERT_EQ(converted.exit_code, 0) << converted.output;
  const std::string mask = segment(dir, clip);
  const std::string out = dir.file("out.y4m");
  const auto result = test::run_command(std::string(STFX_CLI) + " render " + clip + " --object " + mask +
                                        " --object-effect standstill@15 -o " + out);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  auto reader = open_reader(out, {});
  ASSERT_TRUE(reader) << reader.error().message;
  const auto frames = test::read_all(**reader);
  ASSERT_FALSE(frames.empty());
  ASSERT_EQ(frames.front().format.model, ColourModel::Yuv420);
  auto input = open_reader(clip, {});
  ASSERT_TRUE(input) << input.error().message;
  check_standstill(test::read_all(**input), frames);
}

// surface:FILE with every surface the plane t = 15 (two constant
// heightfields): the object as at frame 15 in every output frame, over the
// rest played flat: standstill's physics from frame 0 on.
TEST(CliObjectEffects, ASurfaceEffectSamplesTheObjectOnItsSurfaces) {
  test::ScratchDir dir;
  const std::string clip = write_clip(dir);
  const std::string mask = segment(dir, clip);
  const std::string surfaces = dir.file("frozen.toml");
  test::write_file(surfaces,
                   "between = \"warp\"\n[[surface]]\nkind = \"heightfield\"\nexpression = \"0\"\n"
                   "t_black = 15\nt_white = 16\n[[surface]]\nkind = \"heightfield\"\nexpression = \"0\"\n"
                   "t_black = 15\nt_white = 16\n");
  // Through the renderer --renderer names: the software one and the
  // VolumePro-style board model.
  for (const char* renderer : {"software", "volumepro"}) {
    const std::string out = dir.file(std::string(renderer) + "-%04d.png");
    const auto result =
        test::run_command(std::string(STFX_CLI) + " render " + clip + " --object " + mask +
                          " --object-effect surface:" + surfaces + " --renderer " + renderer + " -o " + out);
    ASSERT_EQ(result.exit_code, 0) << renderer << "\n" << result.output;
    auto reader = open_reader(out, {});
    ASSERT_TRUE(reader) << reader.error().message;
    auto input = open_reader(clip, {});
    ASSERT_TRUE(input) << input.error().message;
    SCOPED_TRACE(renderer);
    check_standstill(test::read_all(**input), test::read_all(**reader), 0);
  }
  // A surface file that does not read is exit 2 naming it.
  test::write_file(dir.file("bad.toml"), "[[surface]]\nkind = \"sphere\"\n");
  const auto bad = test::run_command(std::string(STFX_CLI) + " render " + clip + " --object " + mask +
                                     " --object-effect surface:" + dir.file("bad.toml") + " -o " + dir.file("b.y4m"));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("bad.toml"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("b.y4m")));
}

// A surface file's kind = "object": t follows the mask's leading (or
// trailing) edge, so each pixel the square crossed shows the frame it
// arrived (left) there, and the rest `outside`'s frame.
TEST(CliObjectEffects, AnObjectSurfaceFollowsTheMasksEdge) {
  test::ScratchDir dir;
  const std::string clip = write_clip(dir);
  // The true mask, written as stfx segment would.
  test::write_grey_clip(dir.file("mask.y4m"), kW, kH, kFrames,
                        [](int x, int y, int t) { return in_square(x, y, t) ? 255 : 0; });
  auto input = open_reader(clip, {});
  ASSERT_TRUE(input);
  const auto frames = test::read_all(**input);
  for (const char* edge : {"leading", "trailing"}) {
    const std::string surfaces = dir.file(std::string(edge) + ".toml");
    test::write_file(
        surfaces,
        std::string("between = \"explicit\"\n[[surface]]\nkind = \"object\"\nmask = \"mask.y4m\"\nedge = \"") + edge +
            "\"\noutside = 3\n");
    const std::string out = dir.file(std::string(edge) + ".png");
    const auto result =
        test::run_command(std::string(STFX_CLI) + " render " + clip + " --surfaces " + surfaces + " --save-surfaces " +
                          dir.file(std::string(edge) + "-saved.toml") + " -o " + out);
    ASSERT_EQ(result.exit_code, 0) << result.output;
    auto reader = open_reader(out, {});
    ASSERT_TRUE(reader) << reader.error().message;
    const auto rendered = test::read_all(**reader);
    ASSERT_EQ(rendered.size(), 1U);
    const Frame& view = rendered.front();
    const int channels = view.format.channels();
    int crossed = 0;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        int t_edge = 3;
        for (int t = 0; t < kFrames; ++t) {
          if (!in_square(x, y, t)) continue;
          t_edge = t;
          if (std::string(edge) == "leading") break;
        }
        crossed += t_edge != 3 ? 1 : 0;
        ASSERT_NEAR(view.planes[0].row(y)[x * channels], frames[static_cast<std::size_t>(t_edge)].planes[0].row(y)[x],
                    1)
            << edge << " (" << x << ", " << y << "): the frame " << t_edge;
      }
    }
    EXPECT_GT(crossed, 0);
    // Saved as it was given: kind = "object", its mask absolute.
    const std::string saved = test::read_file(dir.file(std::string(edge) + "-saved.toml"));
    EXPECT_NE(saved.find("kind = \"object\""), std::string::npos) << saved;
    EXPECT_NE(saved.find(dir.file("mask.y4m")), std::string::npos) << saved;
  }
  // No mask, or an empty one: exit 2 naming the file and the place.
  test::write_file(dir.file("nomask.toml"), "[[surface]]\nkind = \"object\"\n");
  const auto missing = test::run_command(std::string(STFX_CLI) + " render " + clip + " --surfaces " +
                                         dir.file("nomask.toml") + " -o " + dir.file("n.png"));
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("nomask.toml:1:1: surface[0].mask: missing"), std::string::npos) << missing.output;
}

// stfx view --object: looking along t (the default camera), the object's
// voxels alone cover exactly the places the square passed through: in MIP
// their brightest, as an isosurface its tube; nothing elsewhere.
TEST(CliObjectEffects, ViewShowsOnlyTheObjectsTube) {
  test::ScratchDir dir;
  const std::string clip = write_clip(dir);
  const std::string mask = segment(dir, clip);
  const auto swept = [](int x, int y, int margin) {
    for (int t = 0; t < kFrames; ++t) {
      if (!far_from(x, y, t, margin)) return true;
    }
    return false;
  };
  for (const char* mode : {"mip", "iso"}) {
    const std::string out = dir.file(std::string(mode) + ".png");
    const auto result = test::run_command(std::string(STFX_CLI) + " view " + clip + " --object " + mask +
                                          " --renderer software --mode " + mode + " -o " + out);
    ASSERT_EQ(result.exit_code, 0) << result.output;
    auto reader = open_reader(out, {});
    ASSERT_TRUE(reader) << reader.error().message;
    const auto frames = test::read_all(**reader);
    ASSERT_EQ(frames.size(), 1U);
    const Frame& view = frames.front();
    ASSERT_EQ(view.format.width, kW);
    int inside = 0;
    int outside = 0;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const std::uint8_t* pixel = view.planes[0].row(y) + static_cast<std::size_t>(x) * 3;
        const int brightest = std::max({pixel[0], pixel[1], pixel[2]});
        if (swept(x, y, -1)) {  // a pixel inside the swept region
          ASSERT_GT(brightest, 0) << mode << " (" << x << ", " << y << ")";
          ++inside;
        } else if (!swept(x, y, 1)) {
          ASSERT_EQ(brightest, 0) << mode << " (" << x << ", " << y << ")";
          ++outside;
        }
      }
    }
    EXPECT_GT(inside, 0);
    EXPECT_GT(outside, 0);
  }
}

TEST(CliObjectEffects, BadEffectsMasksAndOptionsAreExit2WithTheReason) {
  test::ScratchDir dir;
  const std::string clip = write_clip(dir);
  const std::string mask = segment(dir, clip);
  // A mask of the wrong size and one of the wrong length.
  const std::string small = dir.file("small.y4m");
  ASSERT_EQ(test::run_command(std::string(STFX_CLI) + " render " + clip +
                              " --front '0,0,0;1,0,0;0,1,0' --slices 30 --mode parallel --scale 2 -o " + small)
                .exit_code,
            0);
  const std::string short_mask = dir.file("short.y4m");
  ASSERT_EQ(test::run_command(std::string(STFX_CLI) + " segment " + clip + " --frames 0:20 --box '40,16,8,8@15' -o " +
                              short_mask)
                .exit_code,
            0);
  const std::string kept = dir.file("kept.y4m");
  test::write_file(kept, "keep me\n");
  const std::string object = " --object " + mask;
  const struct {
    std::string args;
    std::string message;
  } cases[] = {
      {object + " -o " + dir.file("a.y4m"), "--object needs --object-effect EFFECT"},
      {" --object-effect remove -o " + dir.file("b.y4m"), "--object-effect goes with --object MASK"},
      {object + " --object-effect freeze -o " + dir.file("c.y4m"), "--object-effect 'freeze': not one of"},
      {object + " --object-effect standstill@30 -o " + dir.file("d.y4m"),
       "--object-effect 'standstill@30': the clip has 30 frames (0..29)"},
      {object + " --object-effect speed:0 -o " + dir.file("e.y4m"), "K a number in (0, 64]"},
      {object + " --object-effect echo:3 -o " + dir.file("f.y4m"), "expected echo:K,D"},
      {object + " --object-effect remove --planes x.planes -o " + dir.file("g.y4m"),
       "--planes does not go with --object"},
      {object + " --object-effect remove --camera sideways -o " + dir.file("h.y4m"),
       "--camera: 'sideways' is not one of auto, fixed, moving"},
      {" --object " + small + " --object-effect remove -o " + dir.file("i.y4m"), "the mask is 48x24, the clip 96x48"},
      {" --object " + short_mask + " --object-effect remove -o " + dir.file("j.y4m"),
       "the mask has 20 frames, the clip 30"},
      {" --object " + dir.file("none.y4m") + " --object-effect remove -o " + dir.file("k.y4m"), "none.y4m"},
      {object + " --object-effect remove -o " + kept, "exists"},
      {object + " --object-effect remove -o " + mask, "is the input"},
  };
  for (const auto& c : cases) {
    const auto result = test::run_command(std::string(STFX_CLI) + " render " + clip + c.args);
    EXPECT_EQ(result.exit_code, 2) << c.args << "\n" << result.output;
    EXPECT_NE(result.output.find(c.message), std::string::npos) << c.args << "\n" << result.output;
    EXPECT_EQ(std::count(result.output.begin(), result.output.end(), '\n'), 1) << result.output;
  }
  EXPECT_EQ(test::read_file(kept), "keep me\n");
  for (const char* name : {"a.y4m", "c.y4m", "d.y4m", "i.y4m", "j.y4m"}) {
    EXPECT_FALSE(std::filesystem::exists(dir.file(name))) << name;
  }
}

}  // namespace
}  // namespace stfx
