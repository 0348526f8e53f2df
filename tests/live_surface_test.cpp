// The live surface effect: a surface file on the rolling buffer (its third
// coordinate the age), keyframed numbers, and visitors pushing control
// points into the past that heal back as Liquid Time's field does.
#include <gtest/gtest.h>

#include "geometry/surface_file.h"
#include "live/surface_effect.h"
#include "live_fixtures.h"

namespace stfx {
namespace {

using namespace live_test;

std::unique_ptr<SurfaceEffect> surface_effect(const std::string& toml, int capacity, SurfaceEffectConfig config = {},
                                              Interpolation interp = Interpolation::Nearest) {
  test::ScratchDir dir;
  const std::string path = dir.file("s.toml");
  test::write_file(path, toml);
  MemoryBudget budget(std::uint64_t{1} << 30);
  auto file = read_surface_file(path, budget);
  EXPECT_TRUE(file) << file.error().message;
  config.file = path;
  auto effect = SurfaceEffect::create(config, std::move(*file), interp, kW, kH, capacity);
  EXPECT_TRUE(effect) << effect.error().message;
  return std::move(*effect);
}

// A flat 4 x 4 bezier net at `age` over a w x h frame.
std::string flat_net(double age, int w = kW, int h = kH) {
  std::string points;
  for (int b = 0; b < 4; ++b) {
    for (int a = 0; a < 4; ++a) {
      points += "[" + std::to_string(-0.5 + a * w / 3.0) + ", " + std::to_string(-0.5 + b * h / 3.0) + ", " +
                std::to_string(age) + "], ";
    }
  }
  return "between = \"explicit\"\n[[surface]]\nkind = \"bezier\"\nsize = [4, 4]\npoints = [" + points + "]\n";
}

TEST(LiveSurface, AHeightfieldShowsEachColumnAtItsAge) {
  // age = 20 u: column i shows the frame 20 (i + 0.5) / 64 frames old (nearest).
  const LiveRig live = coded_live(30);
  auto effect = surface_effect(
      "between = \"explicit\"\n[[surface]]\nkind = \"heightfield\"\nexpression = \"u\"\nt_black = 0\nt_white = 20\n",
      30);
  const Frame out = render(*effect, live);
  expect_space_codes(out);
  for (int i = 0; i < kW; ++i) {
    const int age = static_cast<int>(std::floor(20.0 * (i + 0.5) / kW + 0.5));
    EXPECT_EQ(at(out, i, 10, 0), (8 * (29 - age)) & 255) << i;
  }
}

TEST(LiveSurface, AFlatNetAtAgeZeroIsTheNewestFrameAndIsFilledOnce) {
  const LiveRig live = coded_live(30);
  auto effect = surface_effect(flat_net(0), 30);
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(same_as_age(render(*effect, live), live, 0));
  EXPECT_EQ(effect->refills(), 1) << "an unchanged surface is not recomputed";
  // A keyframed age moves it: recomputed once, then kept.
  double* age = effect->param("surface[0].points[5].age");
  ASSERT_NE(age, nullptr);
  *age = 12.0;
  const Frame bent = render(*effect, live);
  EXPECT_FALSE(same_as_age(bent, live, 0));
  render(*effect, live);
  EXPECT_EQ(effect->refills(), 2);
  EXPECT_EQ(effect->param("surface[0].points[16].age"), nullptr) << "a 4 x 4 net has points 0..15";
  EXPECT_EQ(effect->param("surface[1].points[0].age"), nullptr);
  EXPECT_EQ(effect->param("surface[0].t_black"), nullptr) << "not a heightfield";
}

TEST(LiveSurface, AFileWrittenForAnotherFrameSizeIsScaledToTheBuffers) {
  // The net covers a 256 x 192 frame at age 7: on the 64 x 48 buffer it is
  // exactly the frame 7 old (a plane, found and sampled as one).
  const LiveRig live = coded_live(30);
  SurfaceEffectConfig config;
  config.size = {256, 192};
  auto effect = surface_effect(flat_net(7, 256, 192), 30, config);
  EXPECT_TRUE(same_as_age(render(*effect, live), live, 7));
  // Unscaled, the same file reaches far past the buffer's frame: only its
  // top-left sixteenth lies inside, the rest is background.
  auto unscaled = surface_effect(flat_net(7, 256, 192), 30);
  const Frame out = render(*unscaled, live);
  EXPECT_EQ(at(out, 63, 47, 1), 0);
  // Pixel (3, 2) samples x = 4 * 3 + 1.5: voxel 13 or 14 (a nearest tie).
  const int code = at(out, 3, 2, 1);
  EXPECT_TRUE(code == 4 * 13 || code == 4 * 14) << code;
}

TEST(LiveSurface, VisitorsPushControlPointsIntoThePastAndTheyHeal) {
  SurfaceEffectConfig config;
  config.presence = true;
  config.depth = 20;
  config.radius = 0.3;
  config.attack = 0.1;
  config.relax = 1.0;
  const LiveRig live = coded_live(30);
  auto effect = surface_effect(flat_net(0), 30, config);
  PresenceSnapshot visitor;
  // Control point 5 lies at (20.8, 15.5): a visitor there.
  visitor.add(Visitor{21.3f / kW, 16.0f / kH, 1.0f, 1});
  for (int k = 0; k < 30; ++k) render(*effect, live, 1, k / 30.0, 1.0 / 30, visitor);  // a second: 10 attacks
  EXPECT_NEAR(effect->offset(0, 5), 20.0, 0.01) << "the point under the visitor sinks to the depth";
  EXPECT_EQ(effect->offset(0, 15), 0.0) << "a far point stays";
  const double pushed = effect->offset(0, 5);
  // Under the visitor the surface is older (a Bezier patch follows its
  // inner control points at most ~0.2 of their move), and so is the image
  // (channel 0 codes the push index: the newest is 29).
  const glm::dvec3 p = *effect->point(21.5 / kW, 16.5 / kH);
  EXPECT_GT(p.z, 3.0);
  const Frame pushed_frame = render(*effect, live, 1, 1.0, 1.0 / 30, visitor);
  EXPECT_EQ(at(pushed_frame, 21, 16, 0), (8 * (29 - static_cast<int>(std::floor(p.z + 0.5)))) & 255);
  EXPECT_EQ(at(pushed_frame, 63, 47, 0), (8 * 29) & 255) << "far from the visitor: now";
  // Gone: one relax time later the offset is 1/e of what it was.
  const PresenceSnapshot nobody;
  for (int k = 0; k < 30; ++k) render(*effect, live, 1, 1.0 + k / 30.0, 1.0 / 30, nobody);
  EXPECT_NEAR(effect->offset(0, 5), pushed * std::exp(-1.0), 0.01 * pushed);
  for (int k = 0; k < 600; ++k) render(*effect, live, 1, 2.0 + k / 30.0, 1.0 / 30, nobody);
  EXPECT_EQ(effect->offset(0, 5), 0.0) << "healed exactly";
  EXPECT_TRUE(same_as_age(render(*effect, live), live, 0)) << "healed: the newest frame again, bit for bit";
}

TEST(LiveSurface, WarpFramesCycleAndPingPong) {
  const LiveRig live = coded_live(30);
  SurfaceEffectConfig config;
  config.cycle = PlaneCycle::PingPong;
  auto effect = surface_effect(R"(slices = 3
between = "warp"
[[surface]]
kind = "heightfield"
expression = "0"
t_black = 0
t_white = 0
[[surface]]
kind = "heightfield"
expression = "0"
t_black = 10
t_white = 10
)",
                               30, config);
  const int ages[] = {0, 5, 10, 5, 0, 5};
  for (const int age : ages) EXPECT_TRUE(same_as_age(render(*effect, live), live, age)) << age;
}

}  // namespace
}  // namespace stfx
