// The live path allocates nothing per frame in steady state: Piece::render for
// every effect (passthrough, time map, Liquid Time with a visitor, planes with
// an animated parameter, the visitor effect's three modes), a crossfade, a whole playlist cycle with its scene
// restarts, LiveVolume::offer, and the run loop itself (source, hot-reload
// stat, presence, render, sink), counted with a replaced operator new.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>
#include "control/config.h"
#include "control/piece.h"
#include "control/run_loop.h"
#include "core/memory_budget.h"
#include "counting_new.h"
#include "live/clock.h"
#include "live/frame_intake.h"
#include "live/live_volume.h"
#include "presence/scripted_presence.h"
#include "run_support.h"
#include "software/software_renderer.h"
#include "sources.h"
#include "test_support.h"

namespace stfx {
namespace {

constexpr int kW = 64;
constexpr int kH = 48;
constexpr double kFps = 30.0;
const FrameFormat kFormat{kW, kH, ColourModel::Rgb};

// Input frames made up front, so only the piece is counted.
std::vector<Frame> input_frames(int count) {
  auto source = open_source("virtual:shapes?size=64x48&fps=30");
  EXPECT_TRUE(source) << source.error().message;
  std::vector<Frame> frames(static_cast<std::size_t>(count));
  for (Frame& f : frames) {
    f.allocate(kFormat);
    double timestamp = 0.0;
    if (source) {
      EXPECT_TRUE(source.value()->next(f, timestamp));
    }
  }
  return frames;
}

std::unique_ptr<Piece> piece_of(const std::string& toml, int threads) {
  auto config = parse_config(toml, "piece.toml");
  EXPECT_TRUE(config) << config.error().message;
  if (!config) return nullptr;
  config->render.threads = threads;
  static SoftwareRenderer renderer;  // outlives every piece of this test binary
  auto piece = Piece::create(*config, kFormat, renderer);
  EXPECT_TRUE(piece) << piece.error().message;
  return piece ? std::move(piece.value()) : nullptr;
}

// Allocations while rendering frames `warm` .. `warm + counted - 1` (times
// start + k / fps), after rendering the first `warm` frames uncounted.
long allocations_while_rendering(const std::string& toml, int threads, int warm, int count, double start = 0.0,
                                 bool visitor = false) {
  auto piece = piece_of(toml, threads);
  if (!piece) return -1;
  const std::vector<Frame> frames = input_frames(warm + count);
  Frame out;
  out.allocate(kFormat);
  PresenceSnapshot presence;
  const LocalTime noon{2, 12 * 3600.0};
  long before = 0;
  for (int k = 0; k < warm + count; ++k) {
    if (k == warm) before = g_allocations.load();
    presence.clear();
    if (visitor) {
      presence.add(Visitor{static_cast<float>(0.2 + 0.01 * k), 0.5f, 1.0f, 1});
      presence.add(Visitor{0.7f, static_cast<float>(0.3 + 0.005 * k), 0.5f, 2});
    }
    (void)piece->ingest(frames[static_cast<std::size_t>(k)]);
    (void)piece->render(start + k / kFps, 1.0 / kFps, noon, presence, out);
  }
  return g_allocations.load() - before;
}

const char* const kPassthrough = R"(
[buffer]
frames = 30
)";

const char* const kTimeMap = R"(
[buffer]
frames = 30
[[scene]]
effect = "time-map"
[scene.time_map]
generator = "noise"
shutter = 3
[[scene.animate]]
param = "gain"
keys = [[0, 0.2], [1, 1]]
)";

const char* const kLiquid = R"(
[buffer]
frames = 30
[[scene]]
effect = "liquid-time"
[scene.liquid]
depth = 25
radius = 0.3
attack = 0.1
diffusion = 0.3
ripple = 0.5
shutter = 2
field_divisor = 4
[[scene.animate]]
param = "radius"
keys = [[0, 0.1], [1, 0.3]]
)";

const char* const kPlanes = R"(
[buffer]
frames = 30
[[scene]]
effect = "planes"
[scene.planes]
front = { age = 10, tilt_x = 12, tilt_y = -4 }
[[scene.animate]]
param = "front.tilt_x"
keys = [[0, -12], [1, 12]]
repeat = "ping-pong"
)";

const char* const kPlanesSweep = R"(
[buffer]
frames = 30
[render]
interpolation = "cubic"
[[scene]]
effect = "planes"
[scene.planes]
mode = "interpolate"
planes = [{ age = 2 }, { age = 20, tilt_x = 10 }, { age = 5, tilt_y = 8 }]
slices = 12
axes = "slerp"
cycle = "ping-pong"
)";

const char* const kCrossfade = R"(
[buffer]
frames = 30
[[scene]]
name = "a"
effect = "time-map"
duration = 10
transition = 5
[[scene]]
name = "b"
effect = "planes"
duration = 10
[scene.planes]
front = { age = 6, tilt_y = 10 }
)";

// Four scenes of 0.5 s with 0.25 s crossfades: a 2 s cycle with every effect,
// every switch restarting (reset()) a scene.
const char* const kPlaylist = R"(
[buffer]
frames = 30
[[scene]]
name = "p"
duration = 0.5
transition = 0.25
[[scene]]
name = "m"
effect = "time-map"
duration = 0.5
transition = 0.25
[[scene]]
name = "l"
effect = "liquid-time"
duration = 0.5
transition = 0.25
[scene.liquid]
depth = 20
ripple = 0.2
[[scene]]
name = "s"
effect = "planes"
duration = 0.5
transition = 0.25
[scene.planes]
front = { age = 4, tilt_x = 6 }
[[scene.animate]]
param = "front.age"
keys = [[0, 2], [0.5, 12]]
)";

TEST(LiveAllocation, PassthroughRendersWithoutAllocating) {
  for (int threads : {1, 2}) EXPECT_EQ(allocations_while_rendering(kPassthrough, threads, 5, 50), 0) << threads;
}

TEST(LiveAllocation, TimeMapRendersWithoutAllocating) {
  for (int threads : {1, 2}) EXPECT_EQ(allocations_while_rendering(kTimeMap, threads, 5, 50), 0) << threads;
}

TEST(LiveAllocation, LiquidTimeWithVisitorsRendersWithoutAllocating) {
  for (int threads : {1, 2}) {
    EXPECT_EQ(allocations_while_rendering(kLiquid, threads, 5, 50, 0.0, /*visitor=*/true), 0) << threads;
  }
}

// Each visitor mode, with statues taken (every 0.2 s), echoes drawn from
// the history and the plate updated, while the visitors move.
TEST(LiveAllocation, VisitorEffectsRenderWithoutAllocating) {
  for (const char* mode : {"freeze", "echo", "remove"}) {
    const std::string toml = std::string("[buffer]\nframes = 30\n[[scene]]\neffect = \"visitors\"\n") +
                             "[scene.visitors]\nmode = \"" + mode +
                             "\"\nafter = 0\nevery = 0.2\nhold = 0.3\nrelax = 0.2\ncopies = 3\nspacing = 5\n" +
                             "[[scene.animate]]\nparam = \"relax\"\nkeys = [[0, 0.2], [1, 0.5]]\n";
    for (int threads : {1, 2}) {
      EXPECT_EQ(allocations_while_rendering(toml, threads, 5, 60, 0.0, /*visitor=*/true), 0) << mode << " " << threads;
    }
  }
}

TEST(LiveAllocation, AnimatedPlanesRenderWithoutAllocating) {
  for (int threads : {1, 2}) {
    EXPECT_EQ(allocations_while_rendering(kPlanes, threads, 5, 50), 0) << threads;
    EXPECT_EQ(allocations_while_rendering(kPlanesSweep, threads, 5, 50), 0) << threads;
  }
}

TEST(LiveAllocation, AnElasticSurfaceWithVisitorsRendersWithoutAllocating) {
  // The shipped elastic screen: keyframed control points and presence
  // change the surface every frame, so its points are recomputed each time.
  std::string toml = test::read_file(test::source_path("config/elastic-screen.toml"));
  const std::string file = "effects/elastic-screen.surfaces.toml";
  toml.replace(toml.find(file), file.size(), test::source_path("config/" + file));
  for (int threads : {1, 2}) {
    EXPECT_EQ(allocations_while_rendering(toml, threads, 5, 50, 0.0, /*visitor=*/true), 0) << threads;
  }
}

TEST(LiveAllocation, ACrossfadeRendersWithoutAllocating) {
  // Frames 5.0 s .. 6.8 s: inside a's 5 s transition into b.
  for (int threads : {1, 2}) {
    EXPECT_EQ(allocations_while_rendering(kCrossfade, threads, 5, 50, 5.0), 0) << threads;
  }
}

TEST(LiveAllocation, AWholePlaylistCycleWithSceneRestartsRendersWithoutAllocating) {
  // One cycle (60 frames) warm, the next one counted.
  for (int threads : {1, 2}) {
    EXPECT_EQ(allocations_while_rendering(kPlaylist, threads, 60, 60, 0.0, /*visitor=*/true), 0) << threads;
  }
}

TEST(LiveAllocation, ClosedHoursRenderWithoutAllocating) {
  const std::string toml = std::string(kPlaylist) + "[schedule]\nopen = [\"10:00-11:00\"]\nidle = \"l\"\n";
  for (const std::string& text : {toml, std::string(kPassthrough) + "[schedule]\nopen = [\"10:00-11:00\"]\n"}) {
    auto piece = piece_of(text, 2);
    ASSERT_TRUE(piece);
    const std::vector<Frame> frames = input_frames(60);
    Frame out;
    out.allocate(kFormat);
    PresenceSnapshot presence;
    long before = 0;
    for (int k = 0; k < 60; ++k) {
      if (k == 10) before = g_allocations.load();
      // Open at 10:59:59.5, closed from 11:00 on.
      const LocalTime when{1, 11 * 3600.0 - 0.5 + k / kFps};
      (void)piece->ingest(frames[static_cast<std::size_t>(k)]);
      (void)piece->render(k / kFps, 1.0 / kFps, when, presence, out);
    }
    EXPECT_EQ(g_allocations.load() - before, 0);
  }
}

TEST(LiveAllocation, PushingIntoTheSoftwareRenderersBufferAllocatesNothing) {
  const std::vector<Frame> frames = input_frames(8);
  for (int step : {1, 3}) {
    SoftwareRenderer renderer;
    ASSERT_TRUE(renderer.allocate(kFormat.plane(0), 16));
    FrameIntake intake({16, step, true});
    auto offer = [&](const Frame& frame) {
      const int copies = intake.copies_of_next(renderer.depth());
      for (int c = 0; c < copies; ++c) ASSERT_TRUE(renderer.push(frame.planes[0].pixels.data()));
    };
    offer(frames[0]);
    const long before = g_allocations.load();
    for (int k = 0; k < 100; ++k) {
      offer(frames[static_cast<std::size_t>(k % 8)]);
      (void)renderer.frames().view();
      (void)renderer.frames().frame_by_age(k % 20);
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << "step " << step;
  }
}

// ---- the run loop ----------------------------------------------------------------

Result<std::unique_ptr<PresenceProvider>> presence_for(const Config& config) {
  if (config.presence.mode == PresenceMode::Script) return make_scripted_presence(config.presence.script);
  return std::unique_ptr<PresenceProvider>(std::make_unique<NoPresence>());
}

// Allocations of the run loop between output frame 20 and output frame 80.
long allocations_in_the_run_loop(const std::string& toml, int threads, bool allocate_at_50 = false) {
  test::ScratchDir dir;
  const std::string path = dir.file("piece.toml");
  test::write_file(path, toml);
  auto config = load_config(path);
  EXPECT_TRUE(config) << config.error().message;
  if (!config) return -1;
  config->render.threads = threads;
  auto source = open_source("virtual:shapes?size=64x48&fps=30");
  EXPECT_TRUE(source) << source.error().message;
  if (!source) return -1;
  NullSink sink;
  VirtualClock clock;
  long at_20 = -1;
  long at_80 = -1;
  RunOptions options = test::software_run();
  options.max_frames = 100;
  options.quiet = true;
  options.watch_config = true;  // one stat() per frame
  options.after_frame = [&at_20, &at_80, allocate_at_50](std::int64_t index) {
    if (index == 20) at_20 = g_allocations.load();
    if (index == 50 && allocate_at_50) {
      int* volatile p = new int(5);
      delete p;
    }
    if (index == 80) at_80 = g_allocations.load();
  };
  auto stats = run_piece(*config, *source.value(), sink, clock, presence_for, options);
  EXPECT_TRUE(stats) << stats.error().message;
  if (!stats) return -1;
  EXPECT_EQ(stats->frames_out, 100);
  EXPECT_GE(at_20, 0);
  EXPECT_GE(at_80, 0);
  return at_80 - at_20;
}

TEST(LiveAllocation, TheRunLoopAllocatesNothingPerFrame) {
  const std::string liquid =
      std::string(kLiquid) +
      "[presence]\nmode = \"script\"\n[[presence.script]]\nkeys = [[0, 0.1, 0.5], [3, 0.9, 0.5]]\n";
  for (int threads : {1, 2}) {
    EXPECT_EQ(allocations_in_the_run_loop(kPassthrough, threads), 0) << "passthrough, threads " << threads;
    EXPECT_EQ(allocations_in_the_run_loop(kTimeMap, threads), 0) << "time-map, threads " << threads;
    EXPECT_EQ(allocations_in_the_run_loop(liquid, threads), 0) << "liquid, threads " << threads;
    EXPECT_EQ(allocations_in_the_run_loop(kPlaylist, threads), 0) << "playlist, threads " << threads;
  }
}

TEST(LiveAllocation, TheRunLoopWindowSeesAnAllocation) {
  EXPECT_EQ(allocations_in_the_run_loop(kPassthrough, 1, /*allocate_at_50=*/true), 1);
}

TEST(LiveAllocation, TheCounterCounts) {
  const long before = g_allocations.load();
  int* volatile p = new int(3);  // volatile: the pair may not be elided
  delete p;
  EXPECT_EQ(g_allocations.load() - before, 1);
}

}  // namespace
}  // namespace stfx
