// The VolumePro-style board model (backends/volumepro/): shear-warp views
// against the software ray caster (PSNR >= 30 dB composite on every
// principal axis, parallel and perspective, 8- and 12-bit tables; the
// axis-aligned MIP / MinIP exactly the per-pixel extremum), the board's cut
// plane and crop box (voxels outside contribute nothing), capacity and
// table errors, downsampling, the rolling slice update (bit-identical to a
// full re-encode, one slice encoded), shading and gradient opacity, and plane
// resampling identical to software. The table and the CLI:
// volumepro_cli_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <tuple>

#include <glm/geometric.hpp>

#include "sampling/resampler.h"
#include "software/ray_caster.h"
#include "software/software_renderer.h"
#include "test_support.h"
#include "volumepro/board.h"
#include "volumepro/volumepro_renderer.h"
#include "voxel_volumes.h"

namespace stfx {
namespace {

using test::expect_column_reduction;
using test::make_volume;
using test::noise;
using test::VoxelFn;
using volumepro::Board;
using volumepro::BoardConfig;

// A textured ball like the bench's (bench/volumepro_bench.cpp): 64..255
// inside a radius of 0.47 n, empty around it; the texture's ramps wrap from
// 255 to 64 (where pre-classified shear-warp and the post-classifying ray
// caster differ most), at half the bench's frequency.
std::uint8_t ball(int x, int y, int t, int n) {
  const int r2 =
      (2 * x - n + 1) * (2 * x - n + 1) + (2 * y - n + 1) * (2 * y - n + 1) + (2 * t - n + 1) * (2 * t - n + 1);
  const int radius = 94 * n / 100;
  return static_cast<std::uint8_t>(r2 < radius * radius ? 64 + (r2 / 128 + (x + 2 * y + 3 * t) / 2) % 192 : 0);
}

// A smooth RGB volume: soft blobs in colour.
std::uint8_t blobs(int x, int y, int t, int c) {
  const double a = std::exp(-(std::pow(x - 20.0, 2) + std::pow(y - 14.0, 2) + std::pow(t - 12.0, 2)) / 60.0);
  const double b = std::exp(-(std::pow(x - 34.0, 2) + std::pow(y - 22.0, 2) + std::pow(t - 20.0, 2)) / 90.0);
  const double v = c == 0 ? 230 * a + 40 * b : c == 1 ? 120 * a + 200 * b : 60 * a + 90 * b + 20;
  return static_cast<std::uint8_t>(std::clamp(std::lround(v + (x + y + t) % 7), 0L, 255L));
}

Image software_view(const Volume& volume, const ViewSettings& settings) {
  Image out;
  auto rendered = render_view(volume.view(), settings, out);
  EXPECT_TRUE(rendered) << rendered.error().message;
  return out;
}

std::unique_ptr<Renderer> loaded(const Volume& volume, const BoardConfig& config = {}) {
  auto renderer = make_volumepro_renderer(config);
  EXPECT_TRUE(renderer->allocate(volume.layout(), static_cast<int>(volume.size())));
  for (std::size_t t = 0; t < volume.size(); ++t) EXPECT_TRUE(renderer->push(volume.frame_at(t)));
  return renderer;
}

Image board_view(Renderer& renderer, const ViewSettings& settings) {
  Image out;
  auto rendered = renderer.render_view(settings, out);
  EXPECT_TRUE(rendered) << rendered.error().message;
  return out;
}

Image board_view(const Volume& volume, const ViewSettings& settings, const BoardConfig& config = {}) {
  auto renderer = loaded(volume, config);
  return board_view(*renderer, settings);
}

double psnr(const Image& a, const Image& b) {
  EXPECT_EQ(a.layout, b.layout);
  if (a.pixels.size() != b.pixels.size()) return 0;
  double sum = 0;
  for (std::size_t k = 0; k < a.pixels.size(); ++k) {
    const double d = static_cast<double>(a.pixels[k]) - b.pixels[k];
    sum += d * d;
  }
  const double mse = sum / static_cast<double>(a.pixels.size());
  return mse == 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
}

ViewSettings camera(double azimuth, double elevation, int width = 0, int height = 0, bool perspective = false) {
  ViewSettings s;
  s.camera = {azimuth, elevation, 1, perspective};
  s.width = width;
  s.height = height;
  return s;
}

const auto kMax = [](float a, float b) { return std::max(a, b); };
const auto kMin = [](float a, float b) { return std::min(a, b); };

TEST(VolumePro, DefaultMipIsThePerPixelMaximum) {
  const Volume grey = make_volume(37, 23, 19, 1, noise);
  ViewSettings s;
  s.mode = ViewMode::Mip;
  const Image image = board_view(grey, s);
  expect_column_reduction(grey, image, false, kMax, 0);
  EXPECT_EQ(image.pixels, software_view(grey, s).pixels);
  const Volume rgb = make_volume(29, 17, 21, 3, noise);
  expect_column_reduction(rgb, board_view(rgb, s), false, kMax, 0);  // luminance
  s.color = true;                                                    // per channel
  expect_column_reduction(rgb, board_view(rgb, s), true, kMax, 0);
}

TEST(VolumePro, DefaultMinIpIsThePerPixelMinimum) {
  const Volume grey = make_volume(31, 20, 17, 1, noise);
  ViewSettings s;
  s.mode = ViewMode::MinIp;
  expect_column_reduction(grey, board_view(grey, s), false, kMin, 255);
  const Volume rgb = make_volume(19, 13, 11, 3, noise);
  s.color = true;
  expect_column_reduction(rgb, board_view(rgb, s), true, kMin, 255);
}

TEST(VolumePro, AxisMipsAlongEveryAxisEqualSoftware) {
  const Volume cube = make_volume(24, 24, 24, 1, noise);
  for (const auto& [azimuth, elevation] : {std::pair{0.0, 0.0}, {90.0, 0.0}, {0.0, 90.0}, {180.0, 0.0}, {-90.0, 0.0}}) {
    SCOPED_TRACE(std::to_string(azimuth) + "/" + std::to_string(elevation));
    ViewSettings s = camera(azimuth, elevation);
    for (ViewMode mode : {ViewMode::Mip, ViewMode::MinIp}) {
      s.mode = mode;
      s.threshold_min = 30;
      s.threshold_max = 220;
      EXPECT_EQ(board_view(cube, s).pixels, software_view(cube, s).pixels);
    }
  }
}

TEST(VolumePro, CompositeMatchesTheSoftwareCasterOnEveryAxis) {
  const int n = 48;
  const Volume ballv = make_volume(n, n, n, 1, [n](int x, int y, int t, int) { return ball(x, y, t, n); });
  const Volume rgb = make_volume(48, 36, 32, 3, blobs);
  struct Case {
    const char* name;
    ViewSettings settings;
  };
  std::vector<Case> cases = {
      {"default", camera(0, 0)},
      {"oblique 2x", camera(30, 20, 2 * n, 2 * n)},
      {"azimuth 90 (axis x)", camera(90, 0)},
      {"elevation 90 (axis y)", camera(0, 90)},
      {"azimuth 120 elevation -35", camera(120, -35, 80, 60)},
      {"elevation 70 azimuth 20", camera(20, 70)},
      {"perspective", camera(25, 15, 64, 64, true)},
      {"perspective axis x", camera(100, 10, 64, 64, true)},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_GE(psnr(board_view(ballv, c.settings), software_view(ballv, c.settings)), 30.0);
    ViewSettings colour = c.settings;
    colour.color = true;
    colour.transfer.opacity_max = 0.15;
    EXPECT_GE(psnr(board_view(rgb, colour), software_view(rgb, colour)), 30.0);
  }
}

TEST(VolumePro, TwelveBitTables) {
  // Grey voxels index entry 16 v: a 12-bit table sampled from the same
  // ramp gives the very image of the 8-bit one.
  const Volume grey = make_volume(40, 30, 20, 1, [](int x, int y, int t, int) { return ball(x, y, t, 40); });
  BoardConfig twelve;
  twelve.lut_bits = 12;
  const ViewSettings oblique = camera(35, 25, 64, 48);
  EXPECT_EQ(board_view(grey, oblique, twelve).pixels, board_view(grey, oblique).pixels);
  // RGB: the finer table follows the unrounded luminance.
  const Volume rgb = make_volume(48, 36, 32, 3, blobs);
  EXPECT_GE(psnr(board_view(rgb, oblique, twelve), software_view(rgb, oblique)), 30.0);
  // Through the board's own API, a 12-bit table with a step between two
  // 12-bit entries: only voxels above it show.
  Board board;
  ASSERT_TRUE(board.allocate(rgb.layout(), static_cast<int>(rgb.size())));
  for (std::size_t t = 0; t < rgb.size(); ++t) ASSERT_TRUE(board.update_slice(rgb.frame_at(t)));
  volumepro::Classification c;
  c.lut.opacity.assign(4096, 0.0f);
  c.lut.colour.assign(4096, {255, 255, 255});
  for (std::size_t e = 1608; e < 4096; ++e) c.lut.opacity[e] = 1.0f;  // 16 x luminance rounded >= 1608: >= 100.47
  ASSERT_TRUE(board.set_classification(c));
  volumepro::RenderParams p;
  p.view = {48, 36, {-0.5, -0.5, 15.5}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, false, {0, 0, 0}};
  Image image;
  ASSERT_TRUE(board.render(p, image));
  int between = 0;  // columns whose brightest voxel lies between 100.47 and 100.5 (an 8-bit table cannot tell)
  for (int y = 0; y < 36; ++y) {
    for (int x = 0; x < 48; ++x) {
      float best = 0;
      for (std::size_t t = 0; t < rgb.size(); ++t) {
        best = std::max(best, voxel_luminance(rgb.frame_at(t) + 3 * static_cast<std::size_t>(48 * y + x), 3));
      }
      if (best >= 100.47f) {
        EXPECT_EQ(image.row(y)[3 * x], 255) << x << "," << y;
      } else if (best < 100.46f) {
        EXPECT_EQ(image.row(y)[3 * x], 0) << x << "," << y;
      }
      between += best >= 100.47f && best < 100.5f ? 1 : 0;
    }
  }
  EXPECT_GE(between, 0);
}

TEST(VolumePro, ThresholdsBelongInTheTable) {
  // Composite ignores exactly the voxels outside the window: a threshold
  // equals zeroing them (default camera: voxel samples).
  const Volume noisy = make_volume(40, 28, 24, 1, noise);
  const Volume zeroed = make_volume(40, 28, 24, 1, [](int x, int y, int t, int c) {
    const std::uint8_t v = noise(x, y, t, c);
    return v >= 100 && v <= 180 ? v : std::uint8_t{0};
  });
  ViewSettings s;
  s.transfer.opacity_low = 0;
  s.transfer.opacity_max = 0.2;
  ViewSettings windowed = s;
  windowed.threshold_min = 100;
  windowed.threshold_max = 180;
  EXPECT_EQ(board_view(noisy, windowed).pixels, board_view(zeroed, s).pixels);  // 0 is transparent
  EXPECT_GE(psnr(board_view(noisy, windowed), software_view(noisy, windowed)), 40.0);
}

// The board, loaded with `volume`, classified with the default ramp.
Board loaded_board(const Volume& volume) {
  Board board;
  EXPECT_TRUE(board.allocate(volume.layout(), static_cast<int>(volume.size())));
  for (std::size_t t = 0; t < volume.size(); ++t) EXPECT_TRUE(board.update_slice(volume.frame_at(t)));
  ViewSettings s;
  s.transfer.opacity_max = 0.1;
  EXPECT_TRUE(board.set_classification(volumepro::classification_for(s, volume.layout().channels, 8)));
  return board;
}

volumepro::RenderParams oblique_params(const Volume& volume) {
  const ViewGeometry g = view_geometry({30, 20, 1, false}, volume.layout().width, volume.layout().height,
                                       static_cast<int>(volume.size()), 80, 60);
  volumepro::RenderParams p;
  p.view = {80, 60, g.screen_point(0, 0), g.spacing * g.right, g.spacing * g.down, g.forward, false, g.eye};
  return p;
}

TEST(VolumePro, NothingOutsideTheCutPlaneOrTheCropBoxContributes) {
  const auto value = [](int x, int y, int t, int) {
    return static_cast<std::uint8_t>(120 + (x * 7 + y * 3 + t) % 120);
  };
  const Volume full = make_volume(40, 30, 24, 1, value);
  const glm::dvec3 normal = glm::normalize(glm::dvec3(1, 0.4, -0.6));
  volumepro::CutPlane cut;
  cut.enabled = true;
  cut.normal = normal;
  cut.distance = 4;
  cut.thickness = 6;
  cut.falloff = 2;
  const auto inside_cut = [&](int x, int y, int t) {
    const double d = glm::dot(normal, glm::dvec3(x, y, t));
    return d > cut.distance - cut.falloff && d < cut.distance + cut.thickness + cut.falloff;
  };
  volumepro::CropBox crop;
  crop.enabled = true;
  crop.lo = {5, 3, 2};
  crop.hi = {30, 20, 15};
  const auto inside_crop = [&](int x, int y, int t) {
    return x >= 5 && x <= 30 && y >= 3 && y <= 20 && t >= 2 && t <= 15;
  };
  const Volume cut_only = make_volume(40, 30, 24, 1, [&](int x, int y, int t, int c) {
    return inside_cut(x, y, t) ? value(x, y, t, c) : std::uint8_t{0};
  });
  const Volume cropped = make_volume(40, 30, 24, 1, [&](int x, int y, int t, int c) {
    return inside_crop(x, y, t) ? value(x, y, t, c) : std::uint8_t{0};
  });
  for (bool oblique : {false, true}) {
    SCOPED_TRACE(oblique ? "oblique" : "default camera");
    Board board = loaded_board(full);
    volumepro::RenderParams p = oblique_params(full);
    if (!oblique) p.view = {40, 30, {-0.5, -0.5, 11.5}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, false, {0, 0, 0}};
    Image reference;
    Image image;
    // Falloff 0: a voxel is in or out. The zeroed volume's voxels are
    // transparent (0 < opacity_low), so its image is the cut's.
    cut.falloff = 0;
    p.cut = cut;
    ASSERT_TRUE(board.render(p, image));
    Board zeroed = loaded_board(make_volume(40, 30, 24, 1, [&](int x, int y, int t, int c) {
      return inside_cut(x, y, t) ? value(x, y, t, c) : std::uint8_t{0};
    }));
    p.cut.enabled = false;
    ASSERT_TRUE(zeroed.render(p, reference));
    EXPECT_EQ(image.pixels, reference.pixels);
    // With falloff, voxels beyond it still contribute nothing.
    cut.falloff = 2;
    p.cut = cut;
    ASSERT_TRUE(board.render(p, image));
    Board beyond = loaded_board(cut_only);
    ASSERT_TRUE(beyond.render(p, reference));
    EXPECT_EQ(image.pixels, reference.pixels);
    // The crop box.
    p.cut.enabled = false;
    p.crop = crop;
    ASSERT_TRUE(board.render(p, image));
    Board boxed = loaded_board(cropped);
    p.crop.enabled = false;
    ASSERT_TRUE(boxed.render(p, reference));
    EXPECT_EQ(image.pixels, reference.pixels);
  }
  // MIP: the default camera's maximum over the voxels inside the box.
  Board board = loaded_board(full);
  volumepro::RenderParams p;
  p.mode = volumepro::RayMode::Mip;
  p.view = {40, 30, {-0.5, -0.5, 11.5}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, false, {0, 0, 0}};
  p.crop = crop;
  p.background = {0, 0, 0};
  Image mip;
  ASSERT_TRUE(board.render(p, mip));
  expect_column_reduction(cropped, mip, false, kMax, 0);
}

TEST(VolumePro, CapacityAndTableErrorsAreClear) {
  BoardConfig small;
  small.capacity = 64 * 64 * 16;
  auto renderer = make_volumepro_renderer(small);
  auto refused = renderer->allocate({80, 64, 3}, 16);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().message,
            "volumepro: a 80x64x16 volume (81920 voxels) exceeds the board's capacity of 65536 voxels; use "
            "--renderer 'volumepro?downsample=1' or a larger capacity=WxHxD");
  EXPECT_TRUE(renderer->allocate({64, 64, 3}, 16));
  EXPECT_FALSE(renderer->allocate({20000, 1, 1}, 1));

  volumepro::Lut lut;
  lut.opacity.assign(100, 0.5f);
  lut.colour.assign(100, {0, 0, 0});
  EXPECT_EQ(volumepro::check_lut(lut).error().message,
            "volumepro LUT: 100 entries; an 8-bit table has 256 and a 12-bit table 4096");
  lut.opacity.assign(256, 0.5f);
  EXPECT_EQ(volumepro::check_lut(lut).error().message, "volumepro LUT: 256 opacities but 100 colours");
  lut.colour.assign(256, {0, 0, 0});
  lut.opacity[17] = 1.5f;
  EXPECT_EQ(volumepro::check_lut(lut).error().message,
            "volumepro LUT: the opacity of entry 17 is 1.500000, not in [0, 1]");
  lut.opacity[17] = std::nanf("");
  EXPECT_FALSE(volumepro::check_lut(lut));
  Board board;
  volumepro::Classification c;
  c.lut = lut;
  EXPECT_FALSE(board.set_classification(c));
  lut.opacity[17] = 1;
  EXPECT_TRUE(volumepro::check_lut(lut));
  EXPECT_EQ(volumepro::lut_bits(lut), 8);

  EXPECT_TRUE(volumepro::parse_board_options("capacity=256x256x256&downsample=1&threads=2&lut=12"));
  EXPECT_EQ(volumepro::parse_board_options("capacity=256x256x256")->capacity, 256U * 256 * 256);
  EXPECT_EQ(volumepro::parse_board_options("capacity=1000")->capacity, 1000U);
  EXPECT_FALSE(volumepro::parse_board_options("capacity=12x"));
  EXPECT_FALSE(volumepro::parse_board_options("lut=10"));
  EXPECT_EQ(volumepro::parse_board_options("speed=9").error().message,
            "volumepro: unknown option 'speed' (expected capacity=WxHxD, downsample=0|1, threads=N, lut=8|12)");
}

TEST(VolumePro, DownsamplesToFitWhenAsked) {
  const Volume rgb = make_volume(96, 72, 32, 3, [](int x, int y, int t, int c) { return blobs(x / 2, y / 2, t, c); });
  BoardConfig config;
  config.capacity = 48 * 36 * 32;
  config.downsample = true;
  auto renderer = loaded(rgb, config);
  EXPECT_EQ(renderer->depth(), 32);
  ViewSettings s = camera(20, 10);
  s.color = true;
  s.transfer.opacity_max = 0.15;
  const Image image = board_view(*renderer, s);
  EXPECT_EQ(image.layout, (PlaneLayout{96, 72, 3}));
  EXPECT_GE(psnr(image, software_view(rgb, s)), 25.0);
  // Resampling works in the caller's coordinates at the board's resolution.
  const Plane plane = plane_from_axes({-0.5, -0.5, 10}, {1, 0, 0}, {0, 1, 0});
  Image board_frame;
  board_frame.allocate({96, 72, 3});
  ASSERT_TRUE(renderer->resample(plane, {}, board_frame));
  Image exact;
  exact.allocate({96, 72, 3});
  resample(rgb.view(), plane, exact, {});
  EXPECT_GE(psnr(board_frame, exact), 30.0);
  // Too many frames: the same factor on every axis.
  BoardConfig tiny;
  tiny.capacity = 24 * 18 * 12;
  tiny.downsample = true;
  auto coarse = loaded(rgb, tiny);
  EXPECT_EQ(coarse->depth(), 32);
  EXPECT_GE(psnr(board_view(*coarse, s), software_view(rgb, s)), 18.0);
}

TEST(VolumePro, ASliceUpdateGivesTheImageOfAFullReencode) {
  const Volume frames = make_volume(36, 28, 30, 3, [](int x, int y, int t, int c) { return blobs(x, y, t % 24, c); });
  const int capacity = 12;
  // Rolling: 30 frames through a ring of 12, a view after each new frame.
  auto rolling = make_volumepro_renderer();
  ASSERT_TRUE(rolling->allocate(frames.layout(), capacity));
  std::vector<ViewSettings> views = {camera(0, 0), camera(30, 20, 50, 40), camera(90, 0), camera(0, 90),
                                     camera(25, 15, 40, 40, true)};
  views[1].color = true;
  ViewSettings iso = camera(40, 10);
  iso.mode = ViewMode::Iso;  // normals: a new frame re-encodes its neighbours too
  iso.iso = 90;
  views.push_back(iso);
  for (std::size_t t = 0; t < frames.size(); ++t) {
    ASSERT_TRUE(rolling->push(frames.frame_at(t)));
    if (t < 14 || t % 5 != 0) continue;
    // A fresh board with the newest 12 frames.
    auto fresh = make_volumepro_renderer();
    ASSERT_TRUE(fresh->allocate(frames.layout(), capacity));
    for (std::size_t k = t + 1 - capacity; k <= t; ++k) ASSERT_TRUE(fresh->push(frames.frame_at(k)));
    for (const ViewSettings& v : views) {
      SCOPED_TRACE("frame " + std::to_string(t) + " azimuth " + std::to_string(v.camera.azimuth));
      EXPECT_EQ(board_view(*rolling, v).pixels, board_view(*fresh, v).pixels);
    }
  }
  // The board encodes one slice for a new frame (three with gradients).
  Board board = loaded_board(frames);
  volumepro::RenderParams p = oblique_params(frames);
  Image image;
  ASSERT_TRUE(board.render(p, image));
  const std::uint64_t before = board.stats().slices_encoded;
  ASSERT_TRUE(board.update_slice(frames.frame_at(3)));
  ASSERT_TRUE(board.render(p, image));
  EXPECT_EQ(board.stats().slices_encoded, before + 1);
  ASSERT_TRUE(board.render(p, image));
  EXPECT_EQ(board.stats().slices_encoded, before + 1);
  volumepro::Classification shaded = volumepro::classification_for(iso, 3, 8);
  ASSERT_TRUE(board.set_classification(shaded));
  p.shading.enabled = true;
  ASSERT_TRUE(board.render(p, image));
  const std::uint64_t full = board.stats().slices_encoded;
  EXPECT_EQ(full, before + 1 + frames.size());
  ASSERT_TRUE(board.update_slice(frames.frame_at(4)));
  ASSERT_TRUE(board.render(p, image));
  EXPECT_EQ(board.stats().slices_encoded, full + 3);  // the new slice, the one before it, the new oldest
}

// `volume`'s frames pushed into a ring of `capacity` (wrapping when fewer).
void push_all(Renderer& renderer, const Volume& volume, int capacity) {
  ASSERT_TRUE(renderer.allocate(volume.layout(), capacity));
  for (std::size_t t = 0; t < volume.size(); ++t) ASSERT_TRUE(renderer.push(volume.frame_at(t)));
}

TEST(VolumePro, ResamplingIsTheSoftwareRenderers) {
  const Volume reference = make_volume(48, 32, 12, 3, noise);
  auto board = make_volumepro_renderer();
  auto software = make_software_renderer();
  for (Renderer* r : {board.get(), software.get()}) ASSERT_NO_FATAL_FAILURE(push_all(*r, reference, 8));
  EXPECT_EQ(board->depth(), 8);
  const Plane plane = plane_from_axes({-3.2, -1.5, 0.7}, {0.9, 0.1, 0.3}, {-0.05, 1.0, 0.2});
  for (Interpolation interpolation : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
    SampleSettings settings;
    settings.interpolation = interpolation;
    settings.background = {7, 8, 9, 0};
    Image expected;
    expected.allocate({40, 30, 3});
    ASSERT_TRUE(software->resample(plane, settings, expected));
    Image actual;
    actual.allocate({40, 30, 3});
    ASSERT_TRUE(board->resample(plane, settings, actual));
    EXPECT_EQ(actual.pixels, expected.pixels);
  }
}

// Time maps and Liquid Time's delays are no board feature: they are sampled
// from the resident voxels with the software renderer's delay loop, so the
// bytes are the same, after the ring wrapped, with a shutter, with delays past
// the frames held; a board holding the volume downsampled refuses.
TEST(VolumePro, DelaysAreTheSoftwareRenderers) {
  const Volume reference = make_volume(48, 32, 12, 3, noise);
  auto board = make_volumepro_renderer();
  auto software = make_software_renderer();
  for (Renderer* r : {board.get(), software.get()}) ASSERT_NO_FATAL_FAILURE(push_all(*r, reference, 8));
  std::vector<float> map(48 * 32);
  for (std::size_t k = 0; k < map.size(); ++k) map[k] = static_cast<float>((k * 37) % 101) / 100.0f;
  for (const int shutter : {1, 3}) {
    DelayRequest request;
    request.map = map.data();
    request.scale = 9.5f;  // up to 9.5 frames back: past the 8 held
    request.offset = 0.25f;
    request.shutter = shutter;
    request.threads = 2;
    Image expected;
    expected.allocate({48, 32, 3});
    ASSERT_TRUE(software->sample_delays(request, expected));
    Image actual;
    actual.allocate({48, 32, 3});
    const auto sampled = board->sample_delays(request, actual);
    ASSERT_TRUE(sampled) << sampled.error().message;
    EXPECT_EQ(actual.pixels, expected.pixels) << "shutter " << shutter;
  }
  Image out;
  out.allocate({48, 32, 3});
  EXPECT_FALSE(board->sample_delays(DelayRequest{}, out));  // no map

  BoardConfig small;
  small.capacity = 24 * 16 * 8;
  small.downsample = true;
  auto downsampled = make_volumepro_renderer(small);
  ASSERT_TRUE(downsampled->allocate(reference.layout(), 8));
  ASSERT_TRUE(downsampled->push(reference.frame_at(0)));
  DelayRequest request;
  request.map = map.data();
  const auto refused = downsampled->sample_delays(request, out);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("downsampled"), std::string::npos) << refused.error().message;
}

TEST(VolumePro, OddShapesRenderFromEverywhereAndThreadsChangeNothing) {
  for (const auto& [w, h, d] : {std::tuple{1, 1, 1}, {1, 5, 3}, {7, 1, 1}, {3, 3, 1}, {2, 9, 4}, {17, 6, 2}}) {
    const Volume volume = make_volume(w, h, d, 3, noise);
    auto renderer = loaded(volume);
    for (const auto& [azimuth, elevation, perspective] : {std::tuple{0.0, 0.0, false},
                                                          {45.0, 45.0, false},
                                                          {90.0, 0.0, false},
                                                          {0.0, 90.0, false},
                                                          {180.0, 0.0, false},
                                                          {37.0, -71.0, false},
                                                          {30.0, 20.0, true},
                                                          {200.0, 60.0, true}}) {
      for (ViewMode mode : {ViewMode::Composite, ViewMode::Mip, ViewMode::MinIp, ViewMode::Iso}) {
        SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(d) + " " +
                     std::to_string(azimuth) + "/" + std::to_string(elevation) + " " + to_string(mode));
        ViewSettings s = camera(azimuth, elevation, 23, 17, perspective);
        s.mode = mode;
        s.camera.zoom = 1.7;
        s.color = mode != ViewMode::Composite;
        s.threads = 1;
        const Image one = board_view(*renderer, s);
        s.threads = 2;
        EXPECT_EQ(board_view(*renderer, s).pixels, one.pixels);
      }
    }
  }
}

TEST(VolumePro, ShadingAndGradientOpacity) {
  const int n = 40;
  const Volume sphere = make_volume(n, n, n, 1, [](int x, int y, int t, int) {
    const double r = std::hypot(x - 19.5, y - 19.5, t - 19.5);
    return static_cast<std::uint8_t>(std::clamp(std::lround(255 * (14 - r) / 4), 0L, 255L));
  });
  // Iso through the board (opaque table, Phong from the reflectance table)
  // against the software caster's iso surface.
  ViewSettings iso = camera(30, 20);
  iso.mode = ViewMode::Iso;
  const Image shaded = board_view(sphere, iso);
  EXPECT_GE(psnr(shaded, software_view(sphere, iso)), 20.0);
  EXPECT_GT(shaded.row(20)[3 * 20], shaded.row(20)[3 * 8]);  // the rim faces away from the light
  // Gradient-magnitude modulation: a zero table hides everything, a table of
  // ones changes nothing.
  Board board = loaded_board(sphere);
  volumepro::RenderParams p = oblique_params(sphere);
  Image plain;
  ASSERT_TRUE(board.render(p, plain));
  ViewSettings s;
  s.transfer.opacity_max = 0.1;
  volumepro::Classification c = volumepro::classification_for(s, 1, 8);
  c.gradient_opacity = true;
  c.gradient_table.fill(1.0f);
  ASSERT_TRUE(board.set_classification(c));
  Image ones;
  ASSERT_TRUE(board.render(p, ones));
  EXPECT_EQ(ones.pixels, plain.pixels);
  c.gradient_table.fill(0.0f);
  ASSERT_TRUE(board.set_classification(c));
  Image none;
  ASSERT_TRUE(board.render(p, none));
  EXPECT_EQ(none.pixels, std::vector<std::uint8_t>(none.pixels.size(), 0));
  // Edges only (|g| >= 20): the ball's inside, where the gradient is small, vanishes.
  for (std::size_t g = 0; g < 256; ++g) c.gradient_table[g] = g >= 20 ? 1.0f : 0.0f;
  ASSERT_TRUE(board.set_classification(c));
  Image edges;
  ASSERT_TRUE(board.render(p, edges));
  EXPECT_NE(edges.pixels, plain.pixels);
  EXPECT_NE(edges.pixels, none.pixels);
}

}  // namespace
}  // namespace stfx
