// Segmenting a chosen object (segment/segment.h) on a synthetic scene from a
// fixed camera with known ground truth: a textured square A crossing a
// textured background and leaving the frame, a second square B moving
// elsewhere. A box on A at frame 20 must give A's mask in every frame where
// it is visible (IoU >= 0.9), nothing of B, and an empty mask once A has
// gone (the tube ends, it does not jump to B). Bad seeds are BadInput.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "core/memory_budget.h"
#include "segment/segment.h"
#include "stv/volume.h"

namespace stfx {
namespace {

constexpr int kW = 96;
constexpr int kH = 48;
constexpr int kFrames = 60;
constexpr int kSide = 20;

std::uint8_t background(int x, int y) {
  return static_cast<std::uint8_t>(60 + (x * 7 + y * 13) % 40);
}
std::uint8_t texture(int x, int y) {
  return static_cast<std::uint8_t>(190 + (x * 5 + y * 3) % 50);
}

int a_left(int t) {
  return 10 + 2 * t;
}  // leaves the frame at t = 43
int b_left(int t) {
  return 70 - t;
}
bool in_a(int x, int y, int t) {
  return x >= a_left(t) && x < a_left(t) + kSide && y >= 2 && y < 2 + kSide;
}
bool in_b(int x, int y, int t) {
  return x >= b_left(t) && x < b_left(t) + 12 && y >= 30 && y < 42;
}

Volume scene(int channels) {
  MemoryBudget budget(std::uint64_t{1} << 30);
  Volume volume = std::move(Volume::create({kW, kH, channels}, kFrames, budget, "scene").value());
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(kW) * kH * channels);
  for (int t = 0; t < kFrames; ++t) {
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        std::uint8_t v = background(x, y);
        if (in_a(x, y, t)) v = texture(x - a_left(t), y);
        if (in_b(x, y, t)) v = texture(x, y - 30);
        for (int c = 0; c < channels; ++c) frame[(static_cast<std::size_t>(y) * kW + x) * channels + c] = v;
      }
    }
    volume.push(frame.data());
  }
  return volume;
}

std::vector<Seed> seeds_of(const std::vector<std::pair<const char*, const char*>>& given) {
  std::vector<Seed> seeds;
  for (const auto& [option, text] : given) {
    auto seed = parse_seed(option, text);
    EXPECT_TRUE(seed) << text;
    if (seed) seeds.push_back(*seed);
  }
  return seeds;
}

TEST(Segment, ABoxFollowsItsObjectUntilItLeavesAndNeverTakesTheOther) {
  for (const int channels : {1, 3}) {
    const Volume volume = scene(channels);
    MemoryBudget budget(std::uint64_t{1} << 30);
    auto mask = segment_object(volume.view(), seeds_of({{"--box", "52,4,16,16@20"}}), {}, budget);
    ASSERT_TRUE(mask) << mask.error().message;
    EXPECT_EQ(mask->first, 0);
    EXPECT_GE(mask->last, 41);
    EXPECT_LE(mask->last, 42);
    for (int t = 0; t < kFrames; ++t) {
      int both = 0;
      int either = 0;
      int of_b = 0;
      for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) {
          const bool got = mask->frame(t)[y * kW + x] != 0;
          const bool truth = in_a(x, y, t);
          both += got && truth ? 1 : 0;
          either += got || truth ? 1 : 0;
          of_b += got && in_b(x, y, t) ? 1 : 0;
        }
      }
      EXPECT_EQ(of_b, 0) << "frame " << t << ": the other square";
      if (t <= mask->last && a_left(t) + 8 <= kW) {
        EXPECT_GE(static_cast<double>(both) / either, 0.9) << "frame " << t << ", " << channels << " channels";
      }
      if (t > mask->last) {
        EXPECT_EQ(either - both, 0) << "frame " << t << ": the tube has ended";
      }
    }
  }
}

// A change the object leaves behind (a patch under its path that turns
// bright as it passes, frames 8..25: a highlight, a bag put down) touches
// the tube once; it must leave the tube once the object is far from it,
// not ride along in every later frame. A wider frame and a faster square
// (4 pixels a frame) than the scene above.
TEST(Segment, AChangeLeftBehindLeavesTheTubeOnceTheObjectIsFar) {
  constexpr int kWide = 160;
  const auto left = [](int t) { return 10 + 4 * t; };
  const auto in_square = [&](int x, int y, int t) { return x >= left(t) && x < left(t) + kSide && y >= 2 && y < 22; };
  const auto in_patch = [](int x, int y) { return x >= 40 && x < 52 && y >= 22 && y < 28; };
  for (const int channels : {1, 3}) {
    MemoryBudget budget(std::uint64_t{1} << 30);
    Volume volume = std::move(Volume::create({kWide, kH, channels}, kFrames, budget, "scene").value());
    std::vector<std::uint8_t> frame(static_cast<std::size_t>(kWide) * kH * channels);
    for (int t = 0; t < kFrames; ++t) {
      for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kWide; ++x) {
          std::uint8_t v = background(x, y);
          if (t >= 8 && t <= 25 && in_patch(x, y)) v = 250;
          if (in_square(x, y, t)) v = texture(x - left(t), y);
          for (int c = 0; c < channels; ++c) frame[(static_cast<std::size_t>(y) * kWide + x) * channels + c] = v;
        }
      }
      volume.push(frame.data());
    }
    auto mask = segment_object(volume.view(), seeds_of({{"--box", "20,4,16,16@2"}}), {}, budget);
    ASSERT_TRUE(mask) << mask.error().message;
    int taken = 0;  // frames the patch was in the tube (while the square was near it)
    for (int t = 8; t <= 25; ++t) {
      int of_patch = 0;
      int of_square = 0;
      for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kWide; ++x) {
          const bool got = mask->frame(t)[y * kWide + x] != 0;
          of_patch += got && in_patch(x, y) ? 1 : 0;
          of_square += got && in_square(x, y, t) ? 1 : 0;
        }
      }
      EXPECT_GE(of_square, kSide * kSide * 9 / 10) << "frame " << t << ", " << channels << " channels";
      // From frame 19 the square's box is more than 32 pixels from the patch's.
      if (t >= 19) {
        EXPECT_EQ(of_patch, 0) << "frame " << t << ", " << channels << " channels";
      } else if (of_patch > 0) {
        ++taken;
      }
    }
    EXPECT_GT(taken, 0) << "the scene must put the patch in the tube while the square is near";
  }
}

// A colour square with a cast shadow (the floor darkened evenly to 0.7 in
// every channel, sharp where it meets the square, over a 14-pixel penumbra
// elsewhere) below it, or the light it throws there (1.25), or a faint warm
// shadow on a pale blue wall (0.97, 0.91, 0.84 per channel: one measured in
// one-by-one-person-detection.mp4), moving with it: with shadows as
// background (the default) the patch's core is not in the mask; with
// --shadows object it is.
TEST(Segment, CastShadowsAndThrownLightAreBackgroundUnlessAsked) {
  constexpr int kWide = 160;
  constexpr int kTall = 80;
  constexpr int kRamp = 14;
  const auto left = [](int t) { return 20 + 2 * t; };
  const auto in_square = [&](int x, int y, int t) { return x >= left(t) && x < left(t) + kSide && y >= 8 && y < 28; };
  // How far inside the patch below the square (x left - 14 .. left + 34,
  // y 28 .. 70) a pixel is, 0..1 over the penumbra (none along the top).
  const auto inside = [&](int x, int y, int t) {
    if (y < 28) return 0.0F;
    const int d = std::min({x - (left(t) - kRamp), left(t) + kSide + kRamp - 1 - x, 69 - y});
    return std::clamp(static_cast<float>(d) / kRamp, 0.0F, 1.0F);
  };
  // The core: the full darkening, beyond the 7x7 texture window's reach of
  // the square (whose contact edge reads as texture, so belongs to it).
  const auto in_core = [&](int x, int y, int t) { return y >= 28 + 4 && inside(x, y, t) >= 1.0F; };
  struct Cast {
    const char* name;
    std::array<float, 3> scale;    // the patch's core over the floor, per channel
    std::array<float, 3> surface;  // the floor's colour, times its grey level
    float level;
  };
  const Cast casts[] = {{"shadow", {0.7F, 0.7F, 0.7F}, {1.2F, 1.0F, 0.7F}, 110.0F},
                        {"light", {1.25F, 1.25F, 1.25F}, {1.2F, 1.0F, 0.7F}, 110.0F},
                        {"faint warm shadow", {0.97F, 0.91F, 0.84F}, {1.0F, 1.05F, 1.15F}, 180.0F}};
  for (const Cast& cast : casts) {
    MemoryBudget budget(std::uint64_t{1} << 30);
    Volume volume = std::move(Volume::create({kWide, kTall, 3}, kFrames, budget, "scene").value());
    std::vector<std::uint8_t> frame(static_cast<std::size_t>(kWide) * kTall * 3);
    for (int t = 0; t < kFrames; ++t) {
      for (int y = 0; y < kTall; ++y) {
        for (int x = 0; x < kWide; ++x) {
          // A lightly textured floor or wall.
          const float base = cast.level + static_cast<float>((x * 7 + y * 13) % 17);
          std::uint8_t* p = frame.data() + (static_cast<std::size_t>(y) * kWide + x) * 3;
          for (std::size_t c = 0; c < 3; ++c) {
            const float scale = 1.0F + (cast.scale[c] - 1.0F) * inside(x, y, t);
            p[c] = static_cast<std::uint8_t>(std::min(255.0F, base * cast.surface[c] * scale + 0.5F));
          }
          if (in_square(x, y, t)) {  // a blue, strongly textured square
            p[0] = static_cast<std::uint8_t>(20 + (x - left(t)) * 9 % 60);
            p[1] = static_cast<std::uint8_t>(40 + y * 11 % 70);
            p[2] = static_cast<std::uint8_t>(200 + (x + y) % 50);
          }
        }
      }
      volume.push(frame.data());
    }
    for (const bool shadows_are_background : {true, false}) {
      SegmentOptions options;
      options.shadows_are_background = shadows_are_background;
      auto mask = segment_object(volume.view(), seeds_of({{"--box", "64,12,12,12@20"}}), options, budget);
      ASSERT_TRUE(mask) << mask.error().message;
      for (int t = 10; t <= 40; t += 10) {
        int square = 0;
        int core = 0;
        int cores = 0;
        for (int y = 0; y < kTall; ++y) {
          for (int x = 0; x < kWide; ++x) {
            const bool got = mask->frame(t)[y * kWide + x] != 0;
            square += got && in_square(x, y, t) ? 1 : 0;
            core += got && in_core(x, y, t) ? 1 : 0;
            cores += in_core(x, y, t) ? 1 : 0;
          }
        }
        const std::string what = std::string(cast.name) + ", frame " + std::to_string(t);
        EXPECT_GE(square, kSide * kSide * 9 / 10) << what;
        if (shadows_are_background) {
          EXPECT_EQ(core, 0) << what << ": background";
        } else {
          EXPECT_GE(core, cores * 9 / 10) << what << ": --shadows object keeps it";
        }
      }
    }
  }
}

TEST(Segment, ANegativeSeedKeepsAnObjectOut) {
  const Volume volume = scene(1);
  MemoryBudget budget(std::uint64_t{1} << 30);
  // Both squares boxed, B excluded by a point on it.
  auto mask = segment_object(
      volume.view(),
      seeds_of({{"--box", "52,4,16,16@20"}, {"--box", "50,30,12,12@20"}, {"--exclude-point", "55,35@20"}}), {}, budget);
  ASSERT_TRUE(mask) << mask.error().message;
  int of_b = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) of_b += mask->frame(20)[y * kW + x] != 0 && in_b(x, y, 20) ? 1 : 0;
  }
  EXPECT_EQ(of_b, 0);
  EXPECT_GT(mask->frame(20)[10 * kW + 60], 0) << "A stays";
}

TEST(Segment, BadSeedsAreBadInput) {
  const Volume volume = scene(1);
  MemoryBudget budget(std::uint64_t{1} << 30);
  const auto fails = [&](const std::vector<std::pair<const char*, const char*>>& given, const std::string& problem) {
    auto mask = segment_object(volume.view(), seeds_of(given), {}, budget);
    ASSERT_FALSE(mask) << problem;
    EXPECT_EQ(mask.error().kind, ErrorKind::BadInput);
    EXPECT_NE(mask.error().message.find(problem), std::string::npos) << mask.error().message;
  };
  fails({{"--point", "5,45@20"}}, "--point '5,45@20': touches nothing that moves");
  fails({{"--box", "52,4,16,16@20"}, {"--point", "30,10@10"}}, "must all be at one frame");
  fails({{"--box", "90,4,16,16@20"}}, "outside the 96x48 frame");
  fails({{"--point", "60,10@60"}}, "past the end");
  MemoryBudget tiny(1000);
  auto mask = segment_object(volume.view(), seeds_of({{"--box", "52,4,16,16@20"}}), {}, tiny);
  ASSERT_FALSE(mask);
  EXPECT_NE(mask.error().message.find("the object mask"), std::string::npos) << mask.error().message;
}

}  // namespace
}  // namespace stfx
