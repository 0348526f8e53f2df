// The object effects' memory (issue 18; the brief: sizes are claimed from
// the memory budget before they are allocated): what an ObjectCompositor
// holds once it has made every frame of every effect, fixed and panning
// (its scratch grown to the largest frame), is within what create() claimed
// beside the mask. Held bytes are the C heap's in use (glibc's mallinfo2:
// small blocks and mapped ones). A budget short of the claim is refused.
#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/memory_budget.h"
#include "segment/camera_motion.h"
#include "segment/object_compositor.h"
#include "segment/object_effect.h"
#include "stv/volume.h"

namespace stfx {
namespace {

constexpr int kW = 160;
constexpr int kH = 96;
constexpr int kFrames = 30;
constexpr int kSide = 24;

std::uint64_t heap_in_use() {
  const struct mallinfo2 info = mallinfo2();
  return static_cast<std::uint64_t>(info.uordblks) + static_cast<std::uint64_t>(info.hblkhd);
}

// A textured square crossing a textured background that pans `pan` pixels a
// frame, with its mask; the camera's motion as the homographies of the pan.
struct Scene {
  Volume volume;
  std::vector<std::uint8_t> mask;
  CameraMotion motion;
};

Scene make_scene(double pan, int channels) {
  Scene scene;
  MemoryBudget budget(std::uint64_t{1} << 30);
  scene.volume = std::move(Volume::create({kW, kH, channels}, kFrames, budget, "scene").value());
  scene.mask.assign(static_cast<std::size_t>(kW) * kH * kFrames, 0);
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(kW) * kH * channels);
  for (int t = 0; t < kFrames; ++t) {
    const int left = 10 + 3 * t;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const bool inside = x >= left && x < left + kSide && y >= 30 && y < 30 + kSide;
        const int scene_x = x + static_cast<int>(pan * t);
        const int level = inside ? 180 + (x - left + y) % 40 : 30 + (scene_x * 7 + y * 13) % 90;
        for (int c = 0; c < channels; ++c) {
          frame[(static_cast<std::size_t>(y) * kW + x) * channels + c] = static_cast<std::uint8_t>(level + 10 * c);
        }
        if (inside) scene.mask[(static_cast<std::size_t>(t) * kH + y) * kW + x] = 255;
      }
    }
    scene.volume.push(frame.data());
  }
  if (pan != 0) {
    for (int t = 0; t < kFrames; ++t) scene.motion.to_reference.push_back({1, 0, pan * t, 0, 1, 0, 0, 0, 1});
  }
  return scene;
}

TEST(ObjectBudget, ACompositorHoldsNoMoreThanItClaimed) {
  if (heap_in_use() == 0) GTEST_SKIP() << "mallinfo2 reports no heap here (a sanitizer's allocator)";
  for (const double pan : {0.0, 1.5}) {
    for (const int channels : {1, 3}) {
      SCOPED_TRACE((pan != 0 ? "panning, " : "fixed, ") + std::to_string(channels) + " channels");
      const Scene scene = make_scene(pan, channels);
      const ObjectSpan span{0, kFrames - 1, kFrames};
      std::vector<std::uint8_t> out(static_cast<std::size_t>(kW) * kH * channels);
      const std::uint64_t before = heap_in_use();
      MemoryBudget budget(std::uint64_t{1} << 30);
      {
        CompositorOptions options;
        options.threads = 2;
        auto compositor = ObjectCompositor::create(scene.volume.view(), scene.mask, scene.motion, options, budget);
        ASSERT_TRUE(compositor) << compositor.error().message;
        for (const char* text : {"standstill@12", "reverse", "speed:2", "remove", "echo:3,4"}) {
          auto effect = parse_object_effect(text);
          ASSERT_TRUE(effect) << effect.error().message;
          for (int k = 0; k < kFrames; ++k) compositor->compose(*effect, span, k, out.data());
        }
        const std::uint64_t held = heap_in_use() - before;
        // The claim covers the mask's own bytes too, which the caller holds.
        EXPECT_LE(held, budget.used()) << "held " << held << " bytes, claimed " << budget.used();
        EXPECT_GT(held, budget.used() / 8) << "the claim is far above what is held: the test measures nothing";
      }
      // A budget of the mask alone is refused with the claim's name.
      MemoryBudget small(scene.mask.size());
      auto refused = ObjectCompositor::create(scene.volume.view(), scene.mask, scene.motion, {}, small);
      ASSERT_FALSE(refused);
      EXPECT_NE(refused.error().message.find("the object effect's masks"), std::string::npos)
          << refused.error().message;
    }
  }
}

}  // namespace
}  // namespace stfx
