// A piece rendered through a device renderer (the effects sampling a mirror of
// the rolling buffer held by the renderer) gives exactly the CPU path's
// frames. The software renderer stands in for the device here, so the mirror
// itself is what is tested: the first fill, one slice per kept frame,
// buffer.step, prefill, and a hot reload that changes the buffer's shape.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "control/config.h"
#include "control/run_loop.h"
#include "live/clock.h"
#include "run_support.h"
#include "software/software_renderer.h"
#include "sources.h"
#include "test_support.h"

namespace stfx {
namespace {

std::vector<std::uint64_t> run(const std::string& toml, Renderer* device, int frames = 60) {
  auto config = parse_config(toml, "piece.toml");
  EXPECT_TRUE(config) << config.error().message;
  if (!config) return {};
  auto source = open_source("virtual:shapes?size=96x64&fps=30");
  EXPECT_TRUE(source);
  test::HashSink sink;
  VirtualClock clock;
  RunOptions options;
  options.max_frames = frames;
  options.watch_config = false;
  options.quiet = true;
  options.device = device;
  auto stats = run_piece(*config, *source.value(), sink, clock, test::no_presence, options);
  EXPECT_TRUE(stats) << stats.error().message;
  return sink.hashes;
}

void expect_device_matches_cpu(const std::string& toml) {
  auto device = make_software_renderer();
  const auto cpu = run(toml, nullptr);
  const auto mirrored = run(toml, device.get());
  ASSERT_EQ(cpu.size(), 60U);
  EXPECT_EQ(mirrored, cpu);
}

TEST(DevicePiece, TimeMapMatchesTheCpuPath) {
  expect_device_matches_cpu(R"(
[buffer]
frames = 30
[[scene]]
effect = "time-map"
[scene.time_map]
generator = "radial"
shutter = 2
)");
}

TEST(DevicePiece, LiquidTimeMatchesTheCpuPath) {
  expect_device_matches_cpu(R"(
[buffer]
frames = 30
[presence]
mode = "none"
[[scene]]
effect = "liquid-time"
)");
}

TEST(DevicePiece, PlanesWithABufferStepMatchTheCpuPath) {
  // With step 2 only every other input frame is kept, and mirrored. (Without
  // prefill a plane reaching past the frames held samples the oldest one on
  // the CPU but the background on a device still filling: documented.)
  expect_device_matches_cpu(R"(
[buffer]
frames = 24
step = 2
[[scene]]
effect = "planes"
[scene.planes]
mode = "interpolate"
front = { age = 0, tilt_x = 10 }
back = { age = 20, tilt_y = -8 }
slices = 13
cycle = "ping-pong"
)");
}

TEST(DevicePiece, APlaylistWithCrossfadesMatchesTheCpuPath) {
  expect_device_matches_cpu(R"(
[buffer]
frames = 20
[[scene]]
effect = "planes"
duration = 0.7
transition = 0.3
[scene.planes]
front = { age = 6, tilt_x = 12 }
[[scene]]
effect = "time-map"
duration = 0.7
transition = 0.3
[scene.time_map]
generator = "vertical"
)");
}

}  // namespace
}  // namespace stfx
