// Object effects (segment/object_effect.h, object_compositor.h) by their
// physics on a synthetic scene with known ground truth: a textured square
// (whose texture brightens a level a frame, so every frame's copy differs)
// moves 2 px a frame across a textured background, seen once from a fixed
// camera and once from one panning 2 px a frame. For each effect and
// output frame k:
//   - each copy of the object (the object as at frame s) shows frame s's
//     pixels at its frame-s place in the scene, within 2 levels (3 for a
//     faded echo over the plate) inside its 2-pixel eroded mask (the true
//     mask, or the segmentation's where the effect uses that);
//   - the object's own place at k, where no copy covers it, shows the true
//     background within 3 levels (the clean plate);
//   - everywhere else the output is the input frame exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "core/memory_budget.h"
#include "segment/camera_motion.h"
#include "segment/object_compositor.h"
#include "segment/object_effect.h"
#include "segment/segment.h"
#include "stv/volume.h"

namespace stfx {
namespace {

constexpr int kW = 192;  // wide enough for ORB's 31-pixel patches
constexpr int kH = 128;
constexpr int kFrames = 40;
constexpr int kSide = 12;
constexpr int kTop = 56;

// On screen, both cameras: 2 px a frame to the right, or (there and back)
// right for 20 frames, then back (each point on its path is covered twice,
// with free frames between).
int square_left(int t, bool there_and_back = false) {
  return there_and_back && t >= 20 ? 6 + 2 * (kFrames - 1 - t) : 6 + 2 * t;
}

// The background at scene column X: value noise (random levels on an 8-px
// lattice, smoothstep-interpolated), not periodic, so that ORB's features
// match one way only, and smooth (no kinks) so that linear resampling
// between pixels is close to the truth.
int lattice_level(int i, int j) {
  const unsigned hash = (static_cast<unsigned>(i) * 73856093U) ^ (static_cast<unsigned>(j) * 19349663U);
  return 20 + static_cast<int>((hash ^ (hash >> 13)) * 2654435761U >> 24) % 111;
}
int background_level(double scene_x, int y) {
  constexpr int kCell = 8;
  const int i = static_cast<int>(std::floor(scene_x / kCell));
  const int j = y / kCell;
  const auto smooth = [](double f) { return f * f * (3 - 2 * f); };
  const double fx = smooth(scene_x / kCell - i);
  const double fy = smooth((y % kCell) / static_cast<double>(kCell));
  const double top = lattice_level(i, j) + (lattice_level(i + 1, j) - lattice_level(i, j)) * fx;
  const double bottom = lattice_level(i, j + 1) + (lattice_level(i + 1, j + 1) - lattice_level(i, j + 1)) * fx;
  return static_cast<int>(std::lround(top + (bottom - top) * fy));
}
int square_level(double u, int v, int t) {
  return static_cast<int>(std::lround(150 + t + 20 * std::sin(0.9 * u) * std::cos(0.7 * v)));
}
std::uint8_t channel_of(int level, int c) {
  const int value = c == 0 ? level : c == 1 ? level * 3 / 4 + 30 : 255 - level;
  return static_cast<std::uint8_t>(std::clamp(value, 0, 255));
}

// Linear resampling of the square's texture half-way between pixels: its
// curvature (20 sin 0.9u) makes up to 2 levels (f''/8) beyond the
// whole-pixel bounds; 2 measured.
constexpr double kSubPixelError = 2;

struct Scene {
  double pan = 0;  // pixels a frame the background moves left
  int channels = 1;
  bool there_and_back = false;
  Volume volume;
  std::vector<std::uint8_t> truth;  // the square's mask, every frame

  // Levels a copy or plate may differ by for being resampled between
  // pixels (a pan by a fraction of a pixel): 0 for whole pixels.
  [[nodiscard]] double resampling_error() const { return pan == std::floor(pan) ? 0.0 : kSubPixelError; }
  [[nodiscard]] int left(int t) const { return square_left(t, there_and_back); }
  [[nodiscard]] bool in_square(int x, int y, int t) const {
    return x >= left(t) && x < left(t) + kSide && y >= kTop && y < kTop + kSide;
  }
  [[nodiscard]] std::uint8_t true_background(int x, int y, int t, int c) const {
    return channel_of(background_level(x + pan * t, y), c);
  }
};

Scene make_scene(double pan, int channels, bool there_and_back = false) {
  Scene scene;
  scene.pan = pan;
  scene.channels = channels;
  scene.there_and_back = there_and_back;
  MemoryBudget budget(std::uint64_t{1} << 30);
  scene.volume = std::move(Volume::create({kW, kH, channels}, kFrames, budget, "scene").value());
  scene.truth.assign(static_cast<std::size_t>(kW) * kH * kFrames, 0);
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(kW) * kH * channels);
  for (int t = 0; t < kFrames; ++t) {
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const bool inside = scene.in_square(x, y, t);
        const int level = inside ? square_level(x - scene.left(t), y - kTop, t) : background_level(x + pan * t, y);
        for (int c = 0; c < channels; ++c) {
          frame[(static_cast<std::size_t>(y) * kW + x) * channels + c] = channel_of(level, c);
        }
        if (inside) scene.truth[(static_cast<std::size_t>(t) * kH + y) * kW + x] = 255;
      }
    }
    scene.volume.push(frame.data());
  }
  return scene;
}

struct Expected {
  int source;
  float opacity;
};

// Chebyshev distance from (x, y) to the square as at frame s, seen at k.
double distance_to_copy(const Scene& scene, int x, int y, int s, int k) {
  const double left = scene.left(s) - scene.pan * (k - s);
  const double dx = std::max({left - x, x - (left + kSide - 1), 0.0});
  const double dy = std::max({kTop - y, y - (kTop + kSide - 1), 0});
  return std::max(dx, static_cast<double>(dy));
}
// Inside the mask used (the truth, or the segmentation's) eroded by 2
// pixels, at frame s, for the point (x, y) of output k: the pixels round
// where it was at s (both neighbours of a point between pixels).
bool deep_inside_copy(const Scene& scene, const std::vector<std::uint8_t>& mask, int x, int y, int s, int k) {
  const double xs = x + scene.pan * (k - s);
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = static_cast<int>(std::floor(xs)) - 2; dx <= static_cast<int>(std::ceil(xs)) + 2; ++dx) {
      const int px = dx;
      const int py = y + dy;
      if (px < 0 || py < 0 || px >= kW || py >= kH) return false;
      if (mask[(static_cast<std::size_t>(s) * kH + py) * kW + px] < 128) return false;
    }
  }
  return true;
}

struct Counts {
  int copies = 0;
  int plate = 0;
  int untouched = 0;
};

// Checks output frame k against the expected copies; counts what it checked.
void check_frame(const Scene& scene, const std::vector<std::uint8_t>& mask, const std::vector<std::uint8_t>& out, int k,
                 const std::vector<Expected>& layers, Counts& counts) {
  const VolumeView view = scene.volume.view();
  const int channels = scene.channels;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const std::uint8_t* got = out.data() + (static_cast<std::size_t>(y) * kW + x) * channels;
      double near_copy = 1 << 20;
      const Expected* inside = nullptr;  // the last copy the pixel is deep inside
      bool clear = true;                 // deep inside or clear of (> 2 px) each copy: no soft edge
      std::vector<bool> deep(layers.size(), false);
      for (std::size_t i = 0; i < layers.size(); ++i) {
        const double distance = distance_to_copy(scene, x, y, layers[i].source, k);
        near_copy = std::min(near_copy, distance);
        deep[i] = deep_inside_copy(scene, mask, x, y, layers[i].source, k);
        if (deep[i]) inside = &layers[i];
        clear = clear && (deep[i] || distance > 2);
      }
      if (inside != nullptr && !clear) continue;  // where copies overlap, one's soft edge over another
      for (int c = 0; c < channels; ++c) {
        if (inside != nullptr) {
          // The copies it is inside, in order, over the background.
          double want = scene.true_background(x, y, k, c);
          for (std::size_t i = 0; i < layers.size(); ++i) {
            if (!deep[i]) continue;
            const int s = layers[i].source;
            const double u = x + scene.pan * (k - s) - scene.left(s);
            want = layers[i].opacity * channel_of(square_level(u, y - kTop, s), c) + (1 - layers[i].opacity) * want;
          }
          ASSERT_NEAR(got[c], want, (inside->opacity == 1.0F ? 2.0 : 3.0) + scene.resampling_error())
              << "copy of frame " << inside->source << " at (" << x << ", " << y << ") of output " << k;
          if (c == 0) ++counts.copies;
        } else if (scene.in_square(x, y, k) && near_copy > 3) {
          ASSERT_NEAR(got[c], scene.true_background(x, y, k, c), 3.0 + scene.resampling_error())
              << "the object's place at (" << x << ", " << y << ") of output " << k << " is not the background";
          if (c == 0) ++counts.plate;
        } else if (!scene.in_square(x, y, k) && near_copy > 4) {
          const int dx = std::max({scene.left(k) - x, x - (scene.left(k) + kSide - 1), 0});
          const int dy = std::max({kTop - y, y - (kTop + kSide - 1), 0});
          if (std::max(dx, dy) <= 4) continue;
          ASSERT_EQ(got[c], view.frames[k][view.voxel_offset(x, y) + c])
              << "(" << x << ", " << y << ") of output " << k << " changed";
          if (c == 0) ++counts.untouched;
        }
      }
    }
  }
}

CameraMotion motion_of(const Scene& scene) {
  if (scene.pan == 0) return {};
  auto motion = estimate_camera_motion(scene.volume.view(), scene.truth, {}, "scene");
  EXPECT_TRUE(motion) << motion.error().message;
  return motion ? *motion : CameraMotion{};
}

// Renders every output frame of `effect` with `mask` and checks it.
void check_effect(const Scene& scene, const std::vector<std::uint8_t>& mask, const std::string& text,
                  const std::function<std::vector<Expected>(int)>& expected) {
  SCOPED_TRACE(text + (scene.pan != 0 ? ", panning" : ", fixed") + ", " + std::to_string(scene.channels) + " channels");
  auto effect = parse_object_effect(text);
  ASSERT_TRUE(effect) << effect.error().message;
  const CameraMotion motion = motion_of(scene);
  ASSERT_EQ(motion.fixed(), scene.pan == 0);
  MemoryBudget budget(std::uint64_t{1} << 30);
  auto compositor = ObjectCompositor::create(scene.volume.view(), mask, motion, {}, budget);
  ASSERT_TRUE(compositor) << compositor.error().message;
  ObjectSpan span{-1, -1, kFrames};
  for (int t = 0; t < kFrames; ++t) {
    const auto* frame = mask.data() + static_cast<std::size_t>(t) * kW * kH;
    if (std::any_of(frame, frame + static_cast<std::ptrdiff_t>(kW) * kH, [](std::uint8_t m) { return m >= 128; })) {
      if (span.first < 0) span.first = t;
      span.last = t;
    }
  }
  ASSERT_EQ(span.first, 0);
  ASSERT_EQ(span.last, kFrames - 1);
  ASSERT_TRUE(check_object_effect(*effect, span));
  std::vector<std::uint8_t> out(static_cast<std::size_t>(kW) * kH * scene.channels);
  Counts counts;
  for (int k = 0; k < kFrames; ++k) {
    compositor->compose(*effect, span, k, out.data());
    check_frame(scene, mask, out, k, expected(k), counts);
    if (::testing::Test::HasFatalFailure()) return;
  }
  // Every check ran somewhere: copies unless removed, the plate unless the
  // object's own copy always covers its place (echo).
  if (effect->kind != ObjectEffect::Kind::Remove) {
    EXPECT_GT(counts.copies, 0);
  }
  if (effect->kind != ObjectEffect::Kind::Echo) {
    EXPECT_GT(counts.plate, 0);
  }
  EXPECT_GT(counts.untouched, 0);
  EXPECT_EQ(compositor->stats().never_free, 0U);
}

const std::vector<std::pair<std::string, std::function<std::vector<Expected>(int)>>>& effects() {
  static const std::vector<std::pair<std::string, std::function<std::vector<Expected>(int)>>> all = {
      {"standstill@20",
       [](int k) {
         return std::vector<Expected>{{k < 20 ? k : 20, 1.0F}};
       }},
      {"reverse",
       [](int k) {
         return std::vector<Expected>{{kFrames - 1 - k, 1.0F}};
       }},
      {"speed:2",
       [](int k) {
         return 2 * k < kFrames ? std::vector<Expected>{{2 * k, 1.0F}} : std::vector<Expected>{};
       }},
      {"remove", [](int) { return std::vector<Expected>{}; }},
      {"echo:2,8",
       [](int k) {
         std::vector<Expected> layers;
         for (int j = 2; j >= 0; --j) {
           if (k - 8 * j >= 0) layers.push_back({k - 8 * j, static_cast<float>(3 - j) / 3.0F});
         }
         return layers;
       }},
  };
  return all;
}

TEST(ObjectEffects, EveryEffectOnAFixedCameraWithTheTrueMask) {
  for (const int channels : {1, 3}) {
    const Scene scene = make_scene(0, channels);
    for (const auto& [text, expected] : effects()) check_effect(scene, scene.truth, text, expected);
  }
}

TEST(ObjectEffects, EveryEffectOnAPanningCameraWithTheTrueMask) {
  for (const int channels : {1, 3}) {
    const Scene scene = make_scene(2, channels);
    for (const auto& [text, expected] : effects()) check_effect(scene, scene.truth, text, expected);
  }
}

// 1.5 pixels a frame: copies and plates from an odd number of frames away
// are resampled between pixels.
TEST(ObjectEffects, EveryEffectOnASubPixelPanWithTheTrueMask) {
  for (const int channels : {1, 3}) {
    const Scene scene = make_scene(1.5, channels);
    for (const auto& [text, expected] : effects()) check_effect(scene, scene.truth, text, expected);
  }
}

// There and back, fixed and under a pan: a scene point on the square's
// path is covered going and again returning, free between (the moving
// camera's plate keeps each scene point's blocked frames as bits); removed,
// the square's place shows the true background in every frame, found
// between the point's two runs and beside them. Echoed, the copies overlap
// where it turns: each pixel is its copies composited in order, the square
// itself opaque on top (nothing under it is made).
TEST(ObjectEffects, AnObjectThatComesBackLeavesThePlateTheFramesBetween) {
  for (const double pan : {0.0, 2.0, 1.5}) {
    for (const int channels : {1, 3}) {
      const Scene scene = make_scene(pan, channels, true);
      check_effect(scene, scene.truth, "remove", [](int) { return std::vector<Expected>{}; });
      for (const auto& [text, expected] : effects()) {
        if (text.starts_with("echo")) check_effect(scene, scene.truth, text, expected);
      }
    }
  }
}

TEST(ObjectEffects, APanningCameraIsFollowedToATwentiethOfAPixel) {
  const Scene scene = make_scene(2, 3);
  auto motion = estimate_camera_motion(scene.volume.view(), scene.truth, {}, "scene");
  ASSERT_TRUE(motion) << motion.error().message;
  ASSERT_FALSE(motion->fixed());
  for (int t = 0; t < kFrames; t += 7) {
    const Homography h = motion->between(t, 0);  // frame t's pixels in frame 0: 2t further right
    for (const auto& [x, y] : {std::pair{10.0, 10.0}, {180.0, 110.0}}) {
      const double w = h[6] * x + h[7] * y + h[8];
      EXPECT_NEAR((h[0] * x + h[1] * y + h[2]) / w, x + 2.0 * t, 0.05) << "frame " << t;
      EXPECT_NEAR((h[3] * x + h[4] * y + h[5]) / w, y, 0.05) << "frame " << t;
    }
  }
  // The fixed camera's scene is recognised as fixed.
  const Scene still = make_scene(0, 1);
  auto none = estimate_camera_motion(still.volume.view(), still.truth, {}, "scene");
  ASSERT_TRUE(none) << none.error().message;
  EXPECT_TRUE(none->fixed());
}

// The test: a box on the square at frame 20, segmented, then every
// effect through that mask; once from each camera.
TEST(ObjectEffects, EveryEffectFromABoxAtFrame20GoesThroughSegmentation) {
  for (const int pan : {0, 2}) {
    const Scene scene = make_scene(pan, 3);
    MemoryBudget budget(std::uint64_t{1} << 30);
    auto seed = parse_seed("--box", "48,58,8,8@20");
    ASSERT_TRUE(seed);
    auto mask = segment_object(scene.volume.view(), {*seed}, {}, budget);
    ASSERT_TRUE(mask) << mask.error().message;
    EXPECT_EQ(mask->camera_moved, pan != 0);
    for (int t = 0; t < kFrames; ++t) {
      int both = 0;
      int either = 0;
      for (std::size_t p = 0; p < static_cast<std::size_t>(kW) * kH; ++p) {
        const bool truth = scene.truth[static_cast<std::size_t>(t) * kW * kH + p] != 0;
        const bool got = mask->voxels[static_cast<std::size_t>(t) * kW * kH + p] != 0;
        both += truth && got ? 1 : 0;
        either += truth || got ? 1 : 0;
      }
      ASSERT_GE(static_cast<double>(both) / either, 0.9) << "frame " << t << (pan != 0 ? ", panning" : ", fixed");
    }
    for (const auto& [text, expected] : effects()) check_effect(scene, mask->voxels, text, expected);
  }
}

}  // namespace
}  // namespace stfx
