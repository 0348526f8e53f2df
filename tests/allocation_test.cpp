// The per-frame path allocates nothing: rendering an output frame (all
// interpolations, RGB and YUV sources, with colour conversion) and pushing a
// frame into a rolling volume, counted with a replaced operator new.
#include <gtest/gtest.h>

#include "counting_new.h"
#include "geometry/slicing.h"
#include "sampling/frame_sampler.h"
#include "software/software_renderer.h"
#include "stv/clip.h"
#include "synthetic.h"

namespace stfx {
namespace {

Clip rgb_clip() {
  Clip clip;
  clip.format = {96, 64, ColourModel::Rgb};
  clip.components.push_back(test::moving_square(96, 64, 40, 5, 1.5, 10, 20, 3));
  return clip;
}

Clip yuv_clip() {
  Clip clip;
  clip.format = {96, 64, ColourModel::Yuv420};
  clip.components.push_back(test::coordinate_volume(96, 64, 40));
  clip.components.push_back(test::coordinate_volume(48, 32, 40));
  clip.components.push_back(test::coordinate_volume(48, 32, 40));
  return clip;
}

// A clip's components, each held by its own software renderer.
struct HeldClip {
  FrameFormat format;
  std::vector<std::unique_ptr<SoftwareRenderer>> renderers;
  [[nodiscard]] std::vector<Renderer*> borrowed() const {
    std::vector<Renderer*> out;
    for (const auto& r : renderers) out.push_back(r.get());
    return out;
  }
};

HeldClip held(Clip clip) {
  HeldClip h;
  h.format = clip.format;
  for (Volume& component : clip.components) {
    h.renderers.push_back(std::make_unique<SoftwareRenderer>());
    EXPECT_TRUE(h.renderers.back()->adopt(std::move(component)));
  }
  return h;
}

long allocations_while_rendering(const HeldClip& clip, ColourModel out_model, Interpolation interp, int threads) {
  const auto planes = make_slices({plane_from_axes({-3, 2, 1}, {0.9, 0.1, 0.2}, {-0.1, 1.0, 0.15}),
                                   plane_from_axes({4, -2, 20}, {1.0, 0.0, -0.1}, {0.05, 0.95, 0.1})},
                                  {SliceMode::Interpolate, 24})
                          .value();
  const FrameFormat format{100, 70, out_model};
  FrameSampler sampler(clip.borrowed(), clip.format, format, interp, 0, threads);
  Frame frame;
  frame.allocate(format);
  EXPECT_TRUE(sampler.sample(planes[0], frame));  // warm-up (thread pool start)
  const long before = g_allocations.load();
  for (const Plane& plane : planes) (void)sampler.sample(plane, frame);
  return g_allocations.load() - before;
}

TEST(Allocation, RenderingAFrameAllocatesNothing) {
  const HeldClip rgb = held(rgb_clip());
  const HeldClip yuv = held(yuv_clip());
  for (auto interp : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
    for (int threads : {1, 2}) {
      EXPECT_EQ(allocations_while_rendering(rgb, ColourModel::Rgb, interp, threads), 0);
      EXPECT_EQ(allocations_while_rendering(rgb, ColourModel::Yuv420, interp, threads), 0);
      EXPECT_EQ(allocations_while_rendering(yuv, ColourModel::Rgb, interp, threads), 0);
      EXPECT_EQ(allocations_while_rendering(yuv, ColourModel::Yuv420, interp, threads), 0);
      EXPECT_EQ(allocations_while_rendering(yuv, ColourModel::Grey, interp, threads), 0);
    }
  }
}

TEST(Allocation, PushingIntoARollingVolumeAllocatesNothing) {
  MemoryBudget budget(1 << 26);
  Volume ring = std::move(Volume::create({64, 48, 3}, 8, budget, "ring").value());
  std::vector<std::uint8_t> frame(64 * 48 * 3, 7);
  const long before = g_allocations.load();
  for (int k = 0; k < 100; ++k) {
    ring.push(frame.data());
    (void)ring.view();
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(Allocation, TheCounterCounts) {
  const long before = g_allocations.load();
  int* volatile p = new int(3);  // volatile: the pair may not be elided
  delete p;
  EXPECT_EQ(g_allocations.load() - before, 1);
}

}  // namespace
}  // namespace stfx
