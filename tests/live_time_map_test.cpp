// The rolling buffer and the time-map effect: ages, prefill, step; polarity,
// generators, gain/offset, fractional delays, shutter, slit-scan, map images.
#include <gtest/gtest.h>

#include "live_fixtures.h"

namespace stfx {
namespace {

using namespace live_test;

TEST(RollingBuffer, AgesCountFromTheNewestAndClampToTheOldestWhileFilling) {
  LiveRig live = make_live(8);
  EXPECT_TRUE(live.empty());
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(live.offer(coded_frame(k)));
  EXPECT_EQ(live.size(), 5);
  EXPECT_EQ(live.capacity(), 8);
  for (int age = 0; age < 5; ++age) EXPECT_EQ(live.frame_by_age(age)[0], 8 * (4 - age)) << "age " << age;
  // Beyond the frames held: the oldest held (frame 0), never garbage; below 0: the newest.
  for (int age = 5; age < 12; ++age) EXPECT_EQ(live.frame_by_age(age), live.frame_by_age(4)) << "age " << age;
  EXPECT_EQ(live.frame_by_age(-3), live.frame_by_age(0));
  for (int age = 0; age < 8; ++age) EXPECT_EQ(live.ages()[age], live.frame_by_age(age)) << "age " << age;
  // The frames are copies: the whole frame round-trips.
  const Frame f3 = coded_frame(3);
  EXPECT_EQ(std::memcmp(live.frame_by_age(1), f3.planes[0].pixels.data(), f3.planes[0].pixels.size()), 0);
  // Past capacity the oldest is dropped: ages 0..7 are frames 11..4.
  for (int k = 5; k < 12; ++k) live.offer(coded_frame(k));
  EXPECT_EQ(live.size(), 8);
  for (int age = 0; age < 8; ++age) EXPECT_EQ(live.frame_by_age(age)[0], 8 * (11 - age)) << "age " << age;
  EXPECT_EQ(live.frame_by_age(100)[0], 8 * 4);
}

TEST(RollingBuffer, PrefillFillsEveryAgeWithTheFirstFrame) {
  LiveRig live = make_live(8, 1, true);
  live.offer(coded_frame(7));
  EXPECT_EQ(live.size(), 8);
  for (int age = 0; age < 8; ++age) EXPECT_EQ(live.frame_by_age(age)[0], 56) << "age " << age;
  live.offer(coded_frame(9));
  EXPECT_EQ(live.frame_by_age(0)[0], 72);
  for (int age = 1; age < 8; ++age) EXPECT_EQ(live.frame_by_age(age)[0], 56) << "age " << age;
}

TEST(RollingBuffer, StepKeepsEveryKthFrameOnly) {
  LiveRig live = make_live(8, 3, false);
  std::vector<int> kept;
  for (int k = 0; k < 10; ++k) {
    if (live.offer(coded_frame(k))) kept.push_back(k);
  }
  EXPECT_EQ(kept, (std::vector<int>{0, 3, 6, 9}));
  EXPECT_EQ(live.offered(), 10u);
  EXPECT_EQ(live.step(), 3);
  ASSERT_EQ(live.size(), 4);
  for (int age = 0; age < 4; ++age) EXPECT_EQ(live.frame_by_age(age)[0], 8 * (9 - 3 * age)) << "age " << age;
}

TEST(RollingBuffer, ViewIsInTimeOrder) {
  LiveRig live = make_live(6);
  for (int k = 0; k < 4; ++k) live.offer(coded_frame(k));
  const VolumeView view = live.view();
  EXPECT_EQ(view.width, kW);
  EXPECT_EQ(view.height, kH);
  EXPECT_EQ(view.channels, 3);
  EXPECT_EQ(view.row_bytes, static_cast<std::size_t>(kW) * 3);
  ASSERT_EQ(view.depth, 6);
  for (int t = 0; t < 6; ++t) EXPECT_EQ(view.frames[t], live.frame_by_age(6 - 1 - t)) << "t " << t;
  EXPECT_EQ(view.frames[5][0], 24);  // newest
  EXPECT_EQ(view.frames[0][0], 0);   // clamped to the oldest held
}

TEST(RollingBuffer, HoldsOneToFourChannelsAndRejectsTheRest) {
  MemoryBudget budget = MemoryBudget::from_physical_ram();
  for (const int channels : {1, 2, 3, 4}) EXPECT_TRUE(LiveVolume::create({kW, kH, channels}, 8, budget));
  EXPECT_FALSE(LiveVolume::create({kW, kH, 5}, 8, budget));
  EXPECT_FALSE(LiveVolume::create(rgb(kW, kH).plane(0), 0, budget));
  // Only the frames held are what a volume view shows, oldest first.
  auto live = LiveVolume::create({kW, kH, 1}, 8, budget);
  ASSERT_TRUE(live);
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(kW) * kH);
  for (int k = 0; k < 3; ++k) {
    std::fill(frame.begin(), frame.end(), static_cast<std::uint8_t>(10 * k));
    live->push(frame.data());
  }
  const VolumeView held = live->held_view();
  ASSERT_EQ(held.depth, 3);
  for (int t = 0; t < 3; ++t) EXPECT_EQ(held.frames[t][0], 10 * t) << "t " << t;
  EXPECT_EQ(live->view().depth, 8);
}

TEST(TimeMap, HorizontalBlackOldestFollowsTheFormula) {
  const LiveRig live = coded_live(kCap);
  TimeMapConfig config;  // horizontal, black-oldest, depth = capacity - 1
  auto effect = time_map(config, kCap);
  const Frame out = render(*effect, live);
  // a = 1 - v, v = (x + 0.5) / W, delay = gain * a * depth + offset.
  expect_delays(out, delays([](int x, int, void*) { return 31.0 * (1.0 - (x + 0.5) / kW); }));
  EXPECT_LE(at(out, 0, 0, 0), 2);         // leftmost column: the oldest (31 * 0.992 frames)
  EXPECT_GE(at(out, kW - 1, 0, 0), 246);  // rightmost: about now
  // No banding: the ramp of delays gives a ramp of many distinct values.
  std::set<int> distinct;
  for (int x = 0; x < kW; ++x) distinct.insert(at(out, x, 10, 0));
  EXPECT_GE(distinct.size(), 60u);
}

TEST(TimeMap, WhiteOldestIsTheReverseAndInvertSwapsPolarity) {
  const LiveRig live = coded_live(kCap);
  TimeMapConfig white;
  white.polarity = MapPolarity::WhiteOldest;
  auto w = time_map(white, kCap);
  const Frame out = render(*w, live);
  expect_delays(out, delays([](int x, int, void*) { return 31.0 * (x + 0.5) / kW; }));
  EXPECT_GE(at(out, 0, 0, 0), 246);
  EXPECT_LE(at(out, kW - 1, 0, 0), 2);

  TimeMapConfig inverted;
  inverted.invert = true;  // black-oldest on 1 - v is white-oldest on v
  auto inv = time_map(inverted, kCap);
  EXPECT_EQ(render(*inv, live).planes[0].pixels, out.planes[0].pixels);
}

TEST(TimeMap, VerticalAndRadialGenerators) {
  const LiveRig live = coded_live(kCap);
  TimeMapConfig vertical;
  vertical.generator = MapGenerator::Vertical;
  auto v = time_map(vertical, kCap);
  expect_delays(render(*v, live), delays([](int, int y, void*) { return 31.0 * (1.0 - (y + 0.5) / kH); }));

  TimeMapConfig radial;
  radial.generator = MapGenerator::Radial;  // v = 1 at the centre: now; 0 at the corners: the oldest
  auto r = time_map(radial, kCap);
  expect_delays(render(*r, live), delays([](int x, int y, void*) {
                  return 31.0 * std::hypot(x + 0.5 - kW / 2.0, y + 0.5 - kH / 2.0) / std::hypot(kW / 2.0, kH / 2.0);
                }));
}

TEST(TimeMap, GainAndOffset) {
  const LiveRig live = coded_live(kCap);
  TimeMapConfig config;
  config.gain = 0.5;
  config.offset = 3.0;
  auto effect = time_map(config, kCap);
  expect_delays(render(*effect, live),
                delays([](int x, int, void*) { return 0.5 * (1.0 - (x + 0.5) / kW) * 31.0 + 3.0; }));
  // The animation hooks write the same parameters.
  ASSERT_NE(effect->param("gain"), nullptr);
  ASSERT_NE(effect->param("offset"), nullptr);
  ASSERT_NE(effect->param("depth"), nullptr);
  EXPECT_EQ(effect->param("tilt"), nullptr);
  *effect->param("gain") = 0.0;
  *effect->param("offset") = 7.0;
  expect_delays(render(*effect, live), delays([](int, int, void*) { return 7.0; }));
  *effect->param("gain") = 1.0;
  *effect->param("offset") = 0.0;
  *effect->param("depth") = 10.0;
  expect_delays(render(*effect, live), delays([](int x, int, void*) { return 10.0 * (1.0 - (x + 0.5) / kW); }));
  // A large offset clamps to the oldest frame, a negative one to now.
  *effect->param("offset") = 100.0;
  EXPECT_TRUE(same_as_age(render(*effect, live), live, kCap - 1));
  *effect->param("offset") = -100.0;
  EXPECT_TRUE(same_as_age(render(*effect, live), live, 0));
}

TEST(TimeMap, FractionalDelayIsTheExactMeanOfTheNeighbours) {
  // Frames with every byte different between neighbours, odd and even values.
  LiveRig live = make_live(16);
  for (int k = 0; k < 16; ++k) {
    Frame f;
    f.allocate(rgb(kW, kH));
    for (std::size_t i = 0; i < f.planes[0].pixels.size(); ++i) {
      f.planes[0].pixels[i] = static_cast<std::uint8_t>((i * 37 + static_cast<std::size_t>(k) * 101 + i / 7) & 255);
    }
    live.offer(f);
  }
  TimeMapConfig config;
  config.gain = 0.0;
  config.offset = 2.5;
  auto effect = time_map(config, 16);
  const Frame out = render(*effect, live);
  const std::uint8_t* a = live.frame_by_age(2);
  const std::uint8_t* b = live.frame_by_age(3);
  for (std::size_t i = 0; i < out.planes[0].pixels.size(); ++i) {
    const int sum = a[i] + b[i];
    ASSERT_EQ(out.planes[0].pixels[i], (sum + 1) / 2) << "byte " << i << ": " << int{a[i]} << ", " << int{b[i]};
  }
  // A whole-frame delay is that frame exactly.
  *effect->param("offset") = 6.0;
  EXPECT_TRUE(same_as_age(render(*effect, live), live, 6));
}

TEST(TimeMap, ShutterAveragesConsecutiveFrames) {
  const LiveRig live = coded_live(kCap);
  TimeMapConfig config;
  config.gain = 0.0;
  config.offset = 2.0;
  config.shutter = 3;
  auto effect = time_map(config, kCap);
  const Frame out = render(*effect, live);
  // Mean of ages 2, 3, 4: the code of age 3.
  expect_delays(out, delays([](int, int, void*) { return 3.0; }), 0.0);
  // With shutter 4 at delay 1: ages 1..4, mean code of age 2.5 exactly.
  config.shutter = 4;
  config.offset = 1.0;
  auto four = time_map(config, kCap);
  expect_delays(render(*four, live), delays([](int, int, void*) { return 2.5; }), 0.0);
  // At the end of the buffer the shutter clamps to the oldest frame.
  config.shutter = 3;
  config.offset = 30.0;  // ages 30, 31, 31
  auto end = time_map(config, kCap);
  const Frame tail = render(*end, live);
  EXPECT_EQ(at(tail, 5, 5, 0), std::lround((8 + 0 + 0) / 3.0));
}

TEST(TimeMap, SlitScanStepsOneFramePerSlit) {
  const LiveRig live = coded_live(kCap);
  TimeMapConfig config;
  config.generator = MapGenerator::SlitScan;
  config.slit_width = 4;
  auto effect = time_map(config, kCap);
  const Frame out = render(*effect, live);
  // 16 slits; the rightmost is now, each slit to the left one frame older.
  expect_delays(out, delays([](int x, int, void*) { return 15.0 - x / 4; }), 0.0);
  for (int x = 4; x < kW; x += 4) EXPECT_EQ(at(out, x, 0, 0) - at(out, x - 1, 0, 0), 8) << "slit edge at " << x;
  for (int x = 1; x < kW; ++x) {
    if (x % 4 != 0) {
      EXPECT_EQ(at(out, x, 0, 0), at(out, x - 1, 0, 0)) << "inside a slit at " << x;
    }
  }
  // A slit width that does not divide the width: the partial slit at the right is now.
  config.slit_width = 5;  // 13 slits, the last of 4 pixels
  auto odd = time_map(config, kCap);
  expect_delays(render(*odd, live), delays([](int x, int, void*) { return 12.0 - x / 5; }), 0.0);
}

TEST(TimeMap, NoiseIsSeededAndSmooth) {
  TimeMapConfig config;
  config.generator = MapGenerator::Noise;
  config.noise_scale = 0.25;
  const auto a = age_fractions(config, nullptr, kW, kH, kCap).value();
  const auto b = age_fractions(config, nullptr, kW, kH, kCap).value();
  EXPECT_EQ(a, b);
  config.seed = 2;
  const auto c = age_fractions(config, nullptr, kW, kH, kCap).value();
  EXPECT_NE(a, c);
  float lo = 1, hi = 0, jump = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const float v = a[static_cast<std::size_t>(y) * kW + x];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      if (x > 0) jump = std::max(jump, std::fabs(v - a[static_cast<std::size_t>(y) * kW + x - 1]));
    }
  }
  EXPECT_GE(lo, 0.0f);
  EXPECT_LE(hi, 1.0f);
  EXPECT_GT(hi - lo, 0.2f);  // it varies
  EXPECT_LT(jump, 0.2f);     // smoothly (16-pixel features)
}

TEST(TimeMap, RejectsAnImageThatWasNotLoaded) {
  TimeMapConfig config;
  config.image = "missing.png";  // set but not loaded
  EXPECT_FALSE(TimeMapEffect::create(config, nullptr, kW, kH, kCap));
}

TEST(TimeMapImage, EightSixteenBitAndFloatMapsGiveTheSameDelays) {
  test::ScratchDir dir;
  // A horizontal ramp of values k / 255, exact in every format.
  std::vector<float> ramp(static_cast<std::size_t>(kW) * kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) ramp[static_cast<std::size_t>(y) * kW + x] = static_cast<float>(4 * x) / 255.0f;
  }
  write_map(dir.file("map8.png"), kW, kH, OIIO::TypeDesc::UINT8, ramp);
  write_map(dir.file("map16.png"), kW, kH, OIIO::TypeDesc::UINT16, ramp);
  write_map(dir.file("mapf.tif"), kW, kH, OIIO::TypeDesc::FLOAT, ramp);
  const GreyMap m8 = load_map(dir.file("map8.png"));
  const GreyMap m16 = load_map(dir.file("map16.png"));
  const GreyMap mf = load_map(dir.file("mapf.tif"));
  for (const GreyMap* m : {&m8, &m16, &mf}) {
    ASSERT_EQ(m->width, kW);
    ASSERT_EQ(m->height, kH);
    for (std::size_t i = 0; i < ramp.size(); ++i) ASSERT_NEAR(m->values[i], ramp[i], 1e-6) << "value " << i;
  }
  const LiveRig live = coded_live(kCap);
  TimeMapConfig config;
  config.image = "map";  // any name: the map is passed in
  std::vector<Frame> outs;
  for (const GreyMap* m : {&m8, &m16, &mf}) outs.push_back(render(*time_map(config, kCap, m), live));
  EXPECT_EQ(outs[0].planes[0].pixels, outs[1].planes[0].pixels) << "8-bit vs 16-bit";
  EXPECT_EQ(outs[0].planes[0].pixels, outs[2].planes[0].pixels) << "8-bit vs float";
  expect_delays(outs[0], delays([](int x, int, void*) { return 31.0 * (1.0 - 4.0 * x / 255.0); }));
}

TEST(TimeMapImage, ColourMapsAreReducedToLuma) {
  test::ScratchDir dir;
  const std::string path = dir.file("colour.png");
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path, OIIO::ImageSpec(4, 2, 3, OIIO::TypeDesc::UINT8)));
  std::vector<std::uint8_t> pixels(4 * 2 * 3, 0);
  pixels[0] = 255;   // red
  pixels[4] = 255;   // green
  pixels[8] = 255;   // blue
  pixels[9] = 255;   // white
  pixels[10] = 255;  //
  pixels[11] = 255;  //
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
  ASSERT_TRUE(out->close());
  const GreyMap map = load_map(path);
  ASSERT_EQ(map.values.size(), 8u);
  EXPECT_NEAR(map.values[0], 0.299, 1e-5);
  EXPECT_NEAR(map.values[1], 0.587, 1e-5);
  EXPECT_NEAR(map.values[2], 0.114, 1e-5);
  EXPECT_NEAR(map.values[3], 1.0, 1e-5);
  EXPECT_EQ(map.values[4], 0.0f);
}

TEST(TimeMapImage, AFailedDecodeReleasesItsMemoryClaim) {
  test::ScratchDir dir;
  MemoryBudget budget(std::uint64_t{1} << 30);
  test::write_file(dir.file("empty.png"), "");
  EXPECT_FALSE(load_map_image(dir.file("empty.png"), budget));
  EXPECT_EQ(budget.used(), 0u);

  // A PNG whose header is intact and whose image data is cut off half way:
  // open() succeeds, read_image() fails after the budget was claimed.
  const int side = 256;
  std::vector<float> noise(static_cast<std::size_t>(side) * side);
  std::uint32_t h = 12345;
  for (float& v : noise) {
    h ^= h << 13;  // xorshift32: incompressible
    h ^= h >> 17;
    h ^= h << 5;
    v = static_cast<float>(h & 0xffff) / 65535.0f;
  }
  write_map(dir.file("whole.png"), side, side, OIIO::TypeDesc::UINT16, noise);
  const std::string png = test::read_file(dir.file("whole.png"));
  ASSERT_GT(png.size(), 10000u);
  test::write_file(dir.file("cut.png"), png.substr(0, png.size() / 2));
  {
    auto probe = OIIO::ImageInput::open(dir.file("cut.png"));
    if (!probe) GTEST_SKIP() << "OpenImageIO does not even open the cut PNG: " << OIIO::geterror();
  }
  auto cut = load_map_image(dir.file("cut.png"), budget);
  ASSERT_FALSE(cut) << "a PNG cut in half decoded";
  EXPECT_EQ(budget.used(), 0u) << "load_map_image kept its claim on the budget after failing: " << cut.error().message;
}

// A colour map is held as one float a pixel while it is read (a strip of
// rows at a time), not as a float copy of every channel first: an RGB map of
// 1200x1000 loads within a budget of 1.25 floats a pixel (the copy needed
// 4, 19 MB), each value its pixel's luma.
TEST(TimeMapImage, AColourMapIsReadInStripsWithinOneFloatAPixel) {
  test::ScratchDir dir;
  const std::string path = dir.file("rgb.png");
  const int w = 1200, h = 1000;
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path, OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::UINT8)));
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(w) * h * 3);
  for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<std::uint8_t>((i * 7 + i / 4800) % 256);
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
  ASSERT_TRUE(out->close());
  MemoryBudget budget(static_cast<std::uint64_t>(w) * h * sizeof(float) * 5 / 4);
  auto map = load_map_image(path, budget);
  ASSERT_TRUE(map) << map.error().message;
  EXPECT_EQ(budget.used(), 0u);
  ASSERT_EQ(map->values.size(), static_cast<std::size_t>(w) * h);
  for (const std::size_t i : {std::size_t{0}, std::size_t{4799}, std::size_t{64 * w + 3}, map->values.size() - 1}) {
    const std::uint8_t* p = pixels.data() + i * 3;
    const double luma = (0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2]) / 255.0;
    EXPECT_NEAR(map->values[i], luma, 1e-5) << "pixel " << i;
  }
}

TEST(TimeMapImage, GreyNowMeansNoShiftAtMidGrey) {
  test::ScratchDir dir;
  std::vector<float> grey(static_cast<std::size_t>(kW) * kH, 128.0f / 255.0f);
  write_map(dir.file("grey.png"), kW, kH, OIIO::TypeDesc::UINT8, grey);
  const GreyMap mid = load_map(dir.file("grey.png"));
  const LiveRig live = coded_live(kCap);
  TimeMapConfig config;
  config.image = "grey.png";
  config.polarity = MapPolarity::GreyNow;
  EXPECT_TRUE(same_as_age(render(*time_map(config, kCap, &mid), live), live, 0));
  // Darker is older: 64 / 255 is half way to black, half the depth.
  const GreyMap darker = uniform_map(kW, kH, 64.0f / 255.0f);
  expect_delays(render(*time_map(config, kCap, &darker), live), delays([](int, int, void*) { return 15.5; }));
  const GreyMap black = uniform_map(kW, kH, 0.0f);
  EXPECT_TRUE(same_as_age(render(*time_map(config, kCap, &black), live), live, kCap - 1));
  // Lighter would be the future: clamped to now.
  const GreyMap light = uniform_map(kW, kH, 0.9f);
  EXPECT_TRUE(same_as_age(render(*time_map(config, kCap, &light), live), live, 0));
}

TEST(TimeMapImage, StretchAndCentreFits) {
  const LiveRig live = coded_live(kCap);
  TimeMapConfig config;
  config.image = "small";
  // A black map of half the size: black-oldest = the whole depth.
  const GreyMap black = uniform_map(kW / 2, kH / 2, 0.0f);
  config.fit = MapFit::Stretch;
  EXPECT_TRUE(same_as_age(render(*time_map(config, kCap, &black), live), live, kCap - 1));
  config.fit = MapFit::Centre;
  const Frame centred = render(*time_map(config, kCap, &black), live);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const bool inside = x >= kW / 4 && x < kW * 3 / 4 && y >= kH / 4 && y < kH * 3 / 4;
      ASSERT_EQ(at(centred, x, y, 0), inside ? 0 : 248) << "x " << x << " y " << y;
    }
  }
  expect_space_codes(centred);
  // Stretch of a half-black, half-white map: the left of the frame old, the right now.
  GreyMap halves = uniform_map(kW / 2, kH / 2, 0.0f);
  for (int y = 0; y < kH / 2; ++y) {
    for (int x = kW / 4; x < kW / 2; ++x) halves.values[static_cast<std::size_t>(y) * (kW / 2) + x] = 1.0f;
  }
  config.fit = MapFit::Stretch;
  const Frame stretched = render(*time_map(config, kCap, &halves), live);
  for (int x = 0; x < kW; ++x) {
    // Map column of output x: (x + 0.5) / 2 - 0.5, bilinear between columns 15 and 16.
    const double mx = std::clamp((x + 0.5) / 2.0 - 0.5, 0.0, kW / 2 - 1.0);
    const double v = std::clamp(mx - 15.0, 0.0, 1.0);
    EXPECT_NEAR(at(stretched, x, 7, 0), code_at_delay(31.0 * (1.0 - v)), 0.6) << "x " << x;
  }
}

}  // namespace
}  // namespace stfx
