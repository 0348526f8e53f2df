// Volume views (view/view.h, software/ray_caster.h) against exact oracles:
// the default orthographic MIP / MinIP is the per-pixel max / min over the
// frames, thresholds ignore exactly the voxels they should, the iso surface
// of a sphere has the sphere's silhouette, the camera's axes, outlines,
// threads and empty-space skipping change nothing they must not; plus golden
// images of views of a real clip (scripts/promote_view_goldens.sh).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "io/format.h"
#include "io/load.h"
#include "sampling/resampler.h"
#include "software/ray_caster.h"
#include "test_support.h"
#include "voxel_volumes.h"

namespace stfx {
namespace {

using test::expect_column_reduction;
using test::make_volume;
using test::noise;
using test::VoxelFn;

Image view(const Volume& volume, const ViewSettings& settings) {
  Image out;
  auto rendered = render_view(volume.view(), settings, out);
  EXPECT_TRUE(rendered) << rendered.error().message;
  return out;
}

std::uint8_t px(const Image& image, int x, int y, int c) {
  return image.row(y)[3 * x + c];
}

const auto kMax = [](float a, float b) { return std::max(a, b); };
const auto kMin = [](float a, float b) { return std::min(a, b); };

TEST(View, DefaultMipIsThePerPixelMaximumGrey) {
  const Volume volume = make_volume(37, 23, 19, 1, noise);
  for (bool skip : {false, true}) {
    ViewSettings s;
    s.mode = ViewMode::Mip;
    s.skip_empty = skip;
    expect_column_reduction(volume, view(volume, s), false, kMax, 0);
  }
}

TEST(View, DefaultMipIsThePerPixelMaximumRgb) {
  const Volume volume = make_volume(29, 17, 21, 3, noise);
  ViewSettings s;
  s.mode = ViewMode::Mip;
  s.color = true;  // per channel
  expect_column_reduction(volume, view(volume, s), true, kMax, 0);
  s.color = false;  // luminance
  expect_column_reduction(volume, view(volume, s), false, kMax, 0);
}

TEST(View, DefaultMinIpIsThePerPixelMinimum) {
  const Volume grey = make_volume(31, 20, 17, 1, noise);
  ViewSettings s;
  s.mode = ViewMode::MinIp;
  expect_column_reduction(grey, view(grey, s), false, kMin, 255);
  const Volume rgb = make_volume(19, 13, 11, 3, noise);
  s.color = true;
  expect_column_reduction(rgb, view(rgb, s), true, kMin, 255);
}

// A bright ball (>= 200) in dim noise (< 60).
std::uint8_t ball_in_noise(int x, int y, int t, bool with_noise) {
  const double r = std::hypot(x - 20.0, y - 14.0, t - 12.0);
  if (r < 9) return static_cast<std::uint8_t>(200 + noise(x, y, t, 0) % 56);
  return with_noise ? static_cast<std::uint8_t>(noise(x, y, t, 1) % 60) : std::uint8_t{0};
}

TEST(View, ThresholdMinIgnoresEveryVoxelBelowIt) {
  const Volume noisy =
      make_volume(40, 28, 24, 1, [](int x, int y, int t, int) { return ball_in_noise(x, y, t, true); });
  const Volume clean =
      make_volume(40, 28, 24, 1, [](int x, int y, int t, int) { return ball_in_noise(x, y, t, false); });
  for (ViewMode mode : {ViewMode::Mip, ViewMode::MinIp, ViewMode::Composite, ViewMode::Iso}) {
    SCOPED_TRACE(to_string(mode));
    ViewSettings s;
    s.mode = mode;
    s.iso = 30;
    s.threshold_min = 60;
    s.transfer.opacity_low = 0;  // noise would be visible without the threshold
    if (mode == ViewMode::Iso) {
      // Which rays hit is decided by the samples alone; the shading's
      // gradient reads the raw neighbourhood, so compare the silhouettes.
      const auto mask = [](const Image& image) {
        std::vector<bool> hit;
        for (std::uint8_t v : image.pixels) hit.push_back(v != 0);
        return hit;
      };
      EXPECT_EQ(mask(view(noisy, s)), mask(view(clean, s)));
    } else {
      EXPECT_EQ(view(noisy, s).pixels, view(clean, s).pixels);
    }
    s.threshold_min = ViewSettings::kUnset;
    EXPECT_NE(view(noisy, s).pixels, view(clean, s).pixels);
  }
}

TEST(View, ThresholdRangeKeepsOnlyVoxelsWithinFive) {
  const Volume volume = make_volume(30, 20, 25, 1, noise);
  ViewSettings s;
  s.mode = ViewMode::Mip;
  s.threshold_range = 100;
  const Image image = view(volume, s);
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 30; ++x) {
      int best = -1;
      for (int t = 0; t < 25; ++t) {
        const int v = noise(x, y, t, 0);
        if (v >= 95 && v <= 105) best = std::max(best, v);
      }
      ASSERT_EQ(px(image, x, y, 0), best < 0 ? 0 : best) << x << "," << y;
    }
  }
}

TEST(View, IsoFindsTheSurfaceOfASphere) {
  constexpr double kRadius = 20;
  const Volume sphere = make_volume(64, 64, 64, 1, [](int x, int y, int t, int) {
    const double r = std::hypot(x - 31.5, y - 31.5, t - 31.5);
    return static_cast<std::uint8_t>(std::lround(255 * std::clamp(kRadius - r + 0.5, 0.0, 1.0)));
  });
  for (double azimuth : {0.0, 35.0}) {
    for (bool perspective : {false, true}) {
      ViewSettings s;
      s.mode = ViewMode::Iso;
      s.camera.azimuth = azimuth;
      s.camera.elevation = azimuth / 2;
      s.camera.perspective = perspective;
      const Image image = view(sphere, s);
      int hits = 0;
      for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) hits += px(image, x, y, 0) != 0 ? 1 : 0;
      // Perspective sees a little less than the great circle from 2 diagonals away.
      const double expected = std::numbers::pi * kRadius * kRadius;
      EXPECT_NEAR(hits / expected, 1.0, perspective ? 0.06 : 0.03) << azimuth << (perspective ? " perspective" : "");
      EXPECT_GT(px(image, 32, 32, 0), 200);  // facing the headlight: bright
      EXPECT_LT(px(image, 32 + 19, 32, 0), px(image, 32, 32, 0));
    }
  }
}

TEST(View, CompositeOfAnEmptyVolumeIsTheBackground) {
  const Volume dim = make_volume(24, 18, 20, 1, [](int x, int, int, int) { return static_cast<std::uint8_t>(x % 16); });
  ViewSettings s;
  s.background = {37, 50, 60};
  s.camera = {40, -25, 0.8, true};
  s.width = 50;
  s.height = 40;
  const Image image = view(dim, s);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 50; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(px(image, x, y, c), s.background[static_cast<std::size_t>(c)]);
}

// The default camera samples each frame at voxel centres, so composite is
// the front-to-back sum over the frames: a transfer function that turns
// opaque at 17 over a volume of 10..23 (in blocks of 8 x 8 pixels, so that
// runs of frames at or below 16 are common) checks every sample that has
// opacity is counted (fours of voxels <= 16 are passed over unblended).
TEST(View, DefaultCompositeIsTheFrontToBackSumOverTheFrames) {
  const Volume volume = make_volume(32, 24, 40, 1, [](int x, int y, int t, int) {
    return static_cast<std::uint8_t>(10 + (t / 3 + (x / 8) * 3 + (y / 8) * 5) % 14);
  });
  ViewSettings s;
  s.transfer.opacity_low = 16;
  s.transfer.opacity_high = 17;
  s.transfer.opacity_max = 0.35;
  s.background = {0, 90, 200};
  for (const bool skip : {true, false}) {
    s.skip_empty = skip;
    const Image image = view(volume, s);
    const VolumeView v = volume.view();
    for (int y = 0; y < 24; ++y) {
      for (int x = 0; x < 32; ++x) {
        double colour = 0, clear = 1;
        for (int t = 0; t < 40 && clear > 0.01; ++t) {
          const double value = v.frames[t][static_cast<std::size_t>(y) * v.row_bytes + static_cast<std::size_t>(x)];
          const double opacity = value <= 16 ? 0 : 0.35;
          colour += clear * opacity * value;
          clear *= 1 - opacity;
        }
        for (int c = 0; c < 3; ++c) {
          const double expected = colour + clear * s.background[static_cast<std::size_t>(c)];
          ASSERT_NEAR(px(image, x, y, c), expected, 1.0) << x << "," << y << " skip " << skip;
        }
      }
    }
  }
}

// A bright cube at late t (t 40..47), x 4..11: looking along +x (azimuth 90)
// the view's right is -t, so it shows on the left; at -90 on the right.
TEST(View, AzimuthNinetyLooksAlongX) {
  const Volume volume = make_volume(16, 16, 50, 1, [](int x, int y, int t, int) {
    return static_cast<std::uint8_t>(t >= 40 && t < 48 && x >= 4 && x < 12 && y >= 4 && y < 12 ? 255 : 0);
  });
  ViewSettings s;
  s.mode = ViewMode::Mip;
  s.width = 100;
  s.height = 40;
  s.camera.zoom = 0.32;  // max(16 / 100, 16 / 40) / 0.32 = 1.25 voxels per pixel
  const auto centroid = [&](double azimuth) {
    s.camera.azimuth = azimuth;
    const Image image = view(volume, s);
    std::vector<std::uint8_t> grey(std::size_t{100} * 40);
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 100; ++x)
        grey[static_cast<std::size_t>(y) * 100 + static_cast<std::size_t>(x)] = px(image, x, y, 0);
    double sum = 0, weighted = 0;
    for (std::size_t k = 0; k < grey.size(); ++k) {
      sum += grey[k];
      weighted += grey[k] * (static_cast<double>(k % 100) + 0.5);
    }
    return weighted / sum;
  };
  // t = 43.5 is 19 voxels past the centre (24.5): 15.2 pixels from the middle.
  EXPECT_NEAR(centroid(90), 50 - 19 / 1.25, 0.6);
  EXPECT_NEAR(centroid(-90), 50 + 19 / 1.25, 0.6);
  EXPECT_NEAR(centroid(0), 50, 0.6);  // x 4..11 is centred
}

TEST(View, PerspectiveAndOrthographicAgreeAtTheCentre) {
  const Volume volume = make_volume(33, 33, 33, 1, noise);
  for (ViewMode mode : {ViewMode::Mip, ViewMode::MinIp, ViewMode::Composite}) {
    ViewSettings s;
    s.mode = mode;
    s.camera.azimuth = 30;
    s.camera.elevation = 10;
    const Image ortho = view(volume, s);
    s.camera.perspective = true;
    const Image persp = view(volume, s);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(px(ortho, 16, 16, c), px(persp, 16, 16, c), 1) << to_string(mode);
    EXPECT_NE(ortho.pixels, persp.pixels);
  }
}

TEST(View, OutlineAndPlanesAreDrawn) {
  const Volume volume = make_volume(20, 20, 20, 1, [](int, int, int, int) { return std::uint8_t{0}; });
  ViewSettings s;
  s.mode = ViewMode::Mip;
  s.camera = {30, 20, 0.6, false};
  s.width = s.height = 64;
  EXPECT_EQ(view(volume, s).pixels, std::vector<std::uint8_t>(std::size_t{64} * 64 * 3, 0));
  s.outline = true;
  s.planes = {plane_from_axes({-0.5, -0.5, 10}, {1, 0, 0}, {0, 1, 0})};
  const Image image = view(volume, s);
  const ViewGeometry g = view_geometry(s.camera, 20, 20, 20, 64, 64);
  int white = 0, yellow = 0;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      white += px(image, x, y, 0) == 235 && px(image, x, y, 2) == 235 ? 1 : 0;
      yellow += px(image, x, y, 0) == 255 && px(image, x, y, 2) == 0 ? 1 : 0;
    }
  }
  EXPECT_GT(white, 100);
  EXPECT_GT(yellow, 60);
  for (const glm::dvec3 corner : {glm::dvec3(-0.5), glm::dvec3(19.5, -0.5, 19.5), glm::dvec3(19.5)}) {
    double x = 0, y = 0;
    ASSERT_TRUE(g.project(corner, x, y));
    EXPECT_NE(px(image, static_cast<int>(std::min(63.0, x)), static_cast<int>(std::min(63.0, y)), 1), 0);
  }
}

// A scene with empty space, structure and every mode's features.
Volume scene(int channels) {
  return make_volume(70, 50, 45, channels, [](int x, int y, int t, int c) {
    const double r = std::hypot(x - 40.0, y - 25.0, t - 22.0);
    if (r < 14) return static_cast<std::uint8_t>(std::clamp(255 - 10 * r + c * 20, 0.0, 255.0));
    if (x >= t / 3 && x < t / 3 + 8 && y >= 5 && y < 13) return static_cast<std::uint8_t>(150 + c * 30);
    return std::uint8_t{0};
  });
}

// Settings of the skipping tests' views: a mode through a camera, the iso level at 100.
ViewSettings settings_of(ViewMode mode, const Camera& camera, int width, int height) {
  ViewSettings s;
  s.mode = mode;
  s.camera = camera;
  s.width = width;
  s.height = height;
  s.iso = 100;
  return s;
}

std::vector<ViewSettings> varied_settings() {
  std::vector<ViewSettings> all;
  for (ViewMode mode : {ViewMode::Composite, ViewMode::Mip, ViewMode::MinIp, ViewMode::Iso}) {
    for (const Camera& camera : {Camera{}, Camera{33, 21, 1.3, false}, Camera{-70, 40, 0.7, true}}) {
      ViewSettings s = settings_of(mode, camera, 90, 70);
      s.transfer.opacity_max = 0.3;
      all.push_back(s);
      s.threshold_min = 120;
      s.color = true;
      s.step = 0.7;
      all.push_back(s);
    }
  }
  return all;
}

TEST(View, ThreadsGiveIdenticalImages) {
  const Volume volume = scene(3);
  for (ViewSettings s : varied_settings()) {
    s.threads = 1;
    const Image one = view(volume, s);
    s.threads = 3;
    ASSERT_EQ(one.pixels, view(volume, s).pixels) << to_string(s.mode) << " az " << s.camera.azimuth;
  }
}

// Whether `viewer` renders `settings` the same with and without skipping.
testing::AssertionResult skipping_changes_nothing(const SoftwareVolumeViewer& viewer, ViewSettings settings) {
  settings.skip_empty = false;
  Image plain;
  if (!viewer.render(settings, plain)) return testing::AssertionFailure() << "the render without skipping failed";
  settings.skip_empty = true;
  Image skipped;
  if (!viewer.render(settings, skipped)) return testing::AssertionFailure() << "the render with skipping failed";
  if (plain.pixels != skipped.pixels) return testing::AssertionFailure() << "skipping changed the image";
  return testing::AssertionSuccess();
}

TEST(View, EmptySpaceSkippingGivesIdenticalImages) {
  for (int channels : {1, 3}) {
    const Volume volume = scene(channels);
    const SoftwareVolumeViewer viewer(volume.view());
    for (const ViewSettings& s : varied_settings()) {
      ASSERT_TRUE(skipping_changes_nothing(viewer, s))
          << channels << " channels, " << to_string(s.mode) << " az " << s.camera.azimuth << " step " << s.step;
    }
  }
}

// The march is compiled once per Highway target (software/ray_march.cpp):
// each gives the same bytes, for grey (the four-sample kernels) and colour
// volumes, with and without skipping, on evenly spaced frames and on a
// frame table wrapped like a ring's (the kernels' two ways to find a frame).
TEST(View, EveryPortableTargetGivesTheSameImage) {
  const std::vector<std::string> targets = portable_kernel_targets();
  ASSERT_GE(targets.size(), 2U) << "this CPU runs one Highway target: nothing to compare";
  for (int channels : {1, 3}) {
    const Volume volume = scene(channels);
    VolumeView wrapped = volume.view();
    std::vector<const std::uint8_t*> frames(wrapped.frames, wrapped.frames + wrapped.depth);
    std::rotate(frames.begin(), frames.begin() + 17, frames.end());  // a ring's oldest frame mid-buffer
    wrapped.frames = frames.data();
    for (const VolumeView& frames_of : {volume.view(), wrapped}) {
      const SoftwareVolumeViewer viewer(frames_of);
      for (ViewSettings s : varied_settings()) {
        for (const bool skip : {false, true}) {
          s.skip_empty = skip;
          std::vector<std::uint8_t> first;
          for (const std::string& target : targets) {
            use_portable_kernel_target(target);
            Image image;
            ASSERT_TRUE(viewer.render(s, image));
            if (first.empty()) {
              first = image.pixels;
            } else {
              ASSERT_EQ(image.pixels, first)
                  << target << " against " << targets.front() << ": " << channels << " channels, " << to_string(s.mode)
                  << " az " << s.camera.azimuth << (skip ? ", skipping" : "")
                  << (frames_of.frames == wrapped.frames ? ", wrapped" : "");
            }
          }
          use_portable_kernel_target("");
        }
      }
    }
  }
}

TEST(View, SkippingJumpsNoVoxelOfALargeSparseScene) {
  // 9 x 7 x 6 bricks: lone voxels (a jump one sample too far misses one),
  // thin slabs and a ball in empty space, so the march jumps cubes of every
  // radius and runs in and out of content.
  const Volume volume = make_volume(144, 112, 96, 1, [](int x, int y, int t, int) {
    if ((x * 7 + y * 13 + t * 5) % 997 == 0) return std::uint8_t{255};
    if (x == 100 && y > 20 && y < 90) return std::uint8_t{200};
    if (t == 70 && x > 30 && x < 60) return std::uint8_t{120};
    const double r = std::hypot(x - 40.0, y - 60.0, t - 30.0);
    return r < 18 ? static_cast<std::uint8_t>(std::clamp(250 - 8 * r, 0.0, 255.0)) : std::uint8_t{0};
  });
  const SoftwareVolumeViewer viewer(volume.view());
  for (ViewMode mode : {ViewMode::Composite, ViewMode::Mip, ViewMode::MinIp, ViewMode::Iso}) {
    for (const Camera& camera : {Camera{}, Camera{30, 20, 1, false}, Camera{0.01, 0, 1.2, false},
                                 Camera{-45, 89.99, 1, false}, Camera{140, -25, 1.5, true}}) {
      for (const double threshold : {ViewSettings::kUnset, 150.0}) {
        ViewSettings s = settings_of(mode, camera, 150, 120);
        s.threshold_min = threshold;
        ASSERT_TRUE(skipping_changes_nothing(viewer, s))
            << to_string(mode) << " az " << camera.azimuth << " el " << camera.elevation << " threshold " << threshold;
      }
    }
  }
}

TEST(View, BadSettingsAreRefused) {
  const Volume volume = make_volume(4, 4, 4, 1, noise);
  Image out;
  ViewSettings s;
  s.step = 0;
  EXPECT_FALSE(render_view(volume.view(), s, out));
  s = {};
  s.camera.zoom = -1;
  EXPECT_FALSE(render_view(volume.view(), s, out));
  s = {};
  s.transfer.opacity_max = 2;
  EXPECT_FALSE(render_view(volume.view(), s, out));
}

// ---- Golden images of views of a real clip --------------------------------

// 60 frames of car-detection.mp4 at a quarter size (4x4 box filter): 192x108x60 RGB.
const Volume& car_volume() {
  static const Volume volume = [] {
    auto reader = open_reader(test::source_path("tests/data/media/car-detection.mp4"), {});
    EXPECT_TRUE(reader);
    MemoryBudget budget(std::uint64_t{1} << 32);
    auto clip = load_clip(**reader, "car-detection.mp4", FrameRange{100, 160}, budget);
    EXPECT_TRUE(clip);
    const Volume& full = clip->components[0];
    const int w = full.layout().width / 4;
    const int h = full.layout().height / 4;
    return make_volume(w, h, 60, 3, [&](int x, int y, int t, int c) {
      int sum = 0;
      for (int dy = 0; dy < 4; ++dy)
        for (int dx = 0; dx < 4; ++dx)
          sum += full.frame_at(static_cast<std::size_t>(
              t))[full.layout().row_bytes() * (4 * y + dy) + static_cast<std::size_t>(3 * (4 * x + dx) + c)];
      return static_cast<std::uint8_t>((sum + 8) / 16);
    });
  }();
  return volume;
}

struct GoldenCase {
  const char* name;
  ViewSettings settings;
};

std::vector<GoldenCase> golden_cases() {
  std::vector<GoldenCase> cases;
  ViewSettings composite;
  composite.camera = {30, 20, 0.8, false};
  composite.width = 200;
  composite.height = 150;
  composite.color = true;
  composite.outline = true;
  composite.planes = {plane_from_axes({-0.5, -0.5, 30}, {1, 0, 0.1}, {0, 1, 0})};
  cases.push_back({"composite-oblique", composite});
  ViewSettings mip;
  mip.mode = ViewMode::Mip;
  mip.color = true;
  cases.push_back({"mip-front", mip});
  ViewSettings iso;
  iso.mode = ViewMode::Iso;
  iso.iso = 170;
  iso.camera = {-40, 15, 0.9, true};
  iso.width = 200;
  iso.height = 150;
  iso.color = true;
  cases.push_back({"iso-perspective", iso});
  ViewSettings minip;
  minip.mode = ViewMode::MinIp;
  minip.camera = {90, 0, 1, false};
  minip.threshold_min = 40;
  minip.width = 120;
  minip.height = 108;
  cases.push_back({"minip-side", minip});
  return cases;
}

double psnr(const Image& a, const Image& b) {
  double sum = 0;
  for (std::size_t k = 0; k < a.pixels.size(); ++k) {
    const double d = static_cast<double>(a.pixels[k]) - b.pixels[k];
    sum += d * d;
  }
  const double mse = sum / static_cast<double>(a.pixels.size());
  return mse == 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
}

TEST(ViewGolden, ViewsOfTheCarClipMatchTheGoldens) {
  const char* promote = std::getenv("STFX_PROMOTE_VIEW_GOLDENS");  // a folder: write the goldens there
  for (const GoldenCase& golden : golden_cases()) {
    SCOPED_TRACE(golden.name);
    const Image image = view(car_volume(), golden.settings);
    Frame frame;
    frame.format = {image.layout.width, image.layout.height, ColourModel::Rgb};
    frame.planes[0] = image;
    const std::string name = std::string(golden.name) + ".png";
    if (promote != nullptr) {
      OutputOptions options;
      options.force = true;
      options.frame_count = 1;
      auto writer = open_writer((std::filesystem::path(promote) / name).string(), frame.format, options);
      ASSERT_TRUE(writer) << writer.error().message;
      ASSERT_TRUE((*writer)->write(frame));
      ASSERT_TRUE((*writer)->finish());
      continue;
    }
    const std::string path = test::source_path("tests/data/golden/views/" + name);
    auto reader = open_reader(path, {});
    ASSERT_TRUE(reader) << reader.error().message << " (scripts/promote_view_goldens.sh makes the goldens)";
    Frame expected;
    expected.allocate((*reader)->info().format);
    auto got = (*reader)->read(expected);
    ASSERT_TRUE(got && *got);
    ASSERT_EQ(expected.format, frame.format);
    EXPECT_GE(psnr(expected.planes[0], image), 40.0);
  }
}

}  // namespace
}  // namespace stfx
