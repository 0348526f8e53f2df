// The clean plate (segment/clean_plate.h) on a textured background with a
// textured square that crosses it slowly (it covers each pixel for more
// than half the frames, so the plain temporal median shows the square):
// with the square's true mask the plate is the background exactly, in
// every voxel order and for grey and RGB; where the object never leaves,
// the pixel is counted and takes the median of all frames.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "core/memory_budget.h"
#include "segment/clean_plate.h"
#include "stv/volume.h"

namespace stfx {
namespace {

constexpr int kW = 96;
constexpr int kH = 40;
constexpr int kFrames = 40;
constexpr int kSide = 24;

std::uint8_t background(int x, int y, int c) {
  return static_cast<std::uint8_t>((x * 37 + y * 91 + c * 53) % 200 + 20);
}
std::uint8_t square_texture(int x, int y, int c) {
  return static_cast<std::uint8_t>((x * 13 + y * 7 + c * 29) % 30 + 225);
}

// The square's left edge at frame t: 1 pixel a frame from x = 20, so it
// covers a pixel for 24 of the 40 frames at most (every pixel is free in some).
int square_left(int t) {
  return 20 + t;
}
bool in_square(int x, int y, int t) {
  return x >= square_left(t) && x < square_left(t) + kSide && y >= 8 && y < 8 + kSide;
}

struct Scene {
  Volume volume;
  std::vector<std::uint8_t> mask;
};

Scene scene(int channels, VoxelOrder order) {
  MemoryBudget budget(std::uint64_t{1} << 30);
  Scene s{std::move(Volume::create({kW, kH, channels}, kFrames, budget, "scene", order).value()), {}};
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(kW) * kH * channels);
  for (int t = 0; t < kFrames; ++t) {
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const bool object = in_square(x, y, t);
        s.mask.push_back(object ? 255 : 0);
        for (int c = 0; c < channels; ++c) {
          frame[(static_cast<std::size_t>(y) * kW + x) * channels + c] =
              object ? square_texture(x - square_left(t), y, c) : background(x, y, c);
        }
      }
    }
    s.volume.push(frame.data());
  }
  return s;
}

TEST(CleanPlate, WithTheObjectsMaskItIsTheBackgroundExactly) {
  for (const int channels : {1, 3}) {
    for (const VoxelOrder order : {VoxelOrder::Rows, VoxelOrder::Strips}) {
      const Scene s = scene(channels, order);
      Image plate;
      auto stats = clean_plate(s.volume.view(), s.mask, plate, 2);
      ASSERT_TRUE(stats) << stats.error().message;
      EXPECT_EQ(stats->never_free, 0U);
      int wrong = 0;
      for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) {
          for (int c = 0; c < channels; ++c) wrong += plate.row(y)[x * channels + c] != background(x, y, c) ? 1 : 0;
        }
      }
      EXPECT_EQ(wrong, 0) << channels << " channels, order " << static_cast<int>(order);
      // Without the mask the slow square stays where it covers a pixel in
      // most frames: the mask is what clears it.
      Image plain;
      ASSERT_TRUE(clean_plate(s.volume.view(), {}, plain, 1));
      int square_left_over = 0;
      for (int x = 0; x < kW; ++x) square_left_over += plain.row(20)[x * channels] != background(x, 20, 0) ? 1 : 0;
      EXPECT_GT(square_left_over, 5) << "the unmasked median should keep part of the slow square";
    }
  }
}

TEST(CleanPlate, APixelTheObjectNeverLeavesTakesTheMedianOfAllFramesAndIsCounted) {
  Scene s = scene(1, VoxelOrder::Rows);
  // A 3 x 2 patch marked as object in every frame.
  for (int t = 0; t < kFrames; ++t) {
    for (int y = 30; y < 32; ++y) {
      for (int x = 70; x < 73; ++x) s.mask[(static_cast<std::size_t>(t) * kH + y) * kW + x] = 200;
    }
  }
  Image plate;
  auto stats = clean_plate(s.volume.view(), s.mask, plate);
  ASSERT_TRUE(stats) << stats.error().message;
  EXPECT_EQ(stats->never_free, 6U);
  EXPECT_EQ(plate.row(30)[70], background(70, 30, 0)) << "most of its frames show the background there";
}

TEST(CleanPlate, AMaskOfTheWrongSizeIsBadInput) {
  const Scene s = scene(1, VoxelOrder::Rows);
  const std::vector<std::uint8_t> short_mask(100, 0);
  Image plate;
  auto stats = clean_plate(s.volume.view(), short_mask, plate);
  ASSERT_FALSE(stats);
  EXPECT_EQ(stats.error().kind, ErrorKind::BadInput);
  EXPECT_NE(stats.error().message.find("the mask has 100 bytes"), std::string::npos) << stats.error().message;
}

}  // namespace
}  // namespace stfx
