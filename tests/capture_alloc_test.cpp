// Frame sources in steady state allocate nothing per frame: every virtual
// scene, a y4m replay (with colour conversion, and with scaling), and the
// fallback wrapper, counted with a replaced operator new. (FFmpeg's own
// av_malloc is not counted: it is out of our hands.)
#include <gtest/gtest.h>

#include "counting_new.h"
#include "frame_helpers.h"
#include "sources.h"
#include "test_support.h"

namespace stfx {
namespace {

// Allocations during `frames` calls of next() after a warm-up frame.
long allocations_per_run(FrameSource& source, int frames) {
  Frame frame;
  frame.allocate(source.info().format);
  double timestamp = 0;
  auto warm = source.next(frame, timestamp);
  EXPECT_TRUE(warm && *warm);
  const long before = g_allocations.load();
  for (int k = 0; k < frames; ++k) {
    auto got = source.next(frame, timestamp);
    if (!got || !*got) {
      ADD_FAILURE() << "source ended or failed at frame " << k;
      break;
    }
  }
  return g_allocations.load() - before;
}

std::unique_ptr<FrameSource> open_ok(const std::string& spec, const SourceOpenOptions& options = {}) {
  auto source = open_source(spec, options);
  EXPECT_TRUE(source) << source.error().message;
  return source ? std::move(*source) : nullptr;
}

TEST(CaptureAllocation, VirtualScenesAllocateNothingPerFrame) {
  for (const std::string scene : {"shapes", "walker", "noise"}) {
    auto source = open_ok("virtual:" + scene + "?size=320x180");
    ASSERT_TRUE(source);
    EXPECT_EQ(allocations_per_run(*source, 30), 0) << scene;
  }
}

TEST(CaptureAllocation, Y4mReplayAllocatesNothingPerFrame) {
  test::ScratchDir dir;
  const std::string path = dir.file("clip.y4m");
  {
    OutputOptions options;
    options.frame_count = 12;
    auto writer = open_writer(path, FrameFormat{64, 48, ColourModel::Yuv420}, options);
    ASSERT_TRUE(writer) << writer.error().message;
    test::write_frames(**writer, test::pattern_frames(FrameFormat{64, 48, ColourModel::Yuv420}, 12));
  }
  auto plain = open_ok("file:" + path);
  ASSERT_TRUE(plain);
  EXPECT_EQ(allocations_per_run(*plain, 10), 0);
  auto scaled = open_ok("file:" + path + "?size=96x64");
  ASSERT_TRUE(scaled);
  EXPECT_EQ(allocations_per_run(*scaled, 10), 0);
}

TEST(CaptureAllocation, FallbackAllocatesNothingPerFrame) {
  SourceOpenOptions match;
  match.size = std::pair{64, 48};
  auto source = make_fallback_source(open_ok("virtual:shapes?size=64x48&frames=5"), open_ok("virtual:noise", match));
  Frame frame;
  frame.allocate(source->info().format);
  double timestamp = 0;
  testing::internal::CaptureStdout();  // the switch logs (and may allocate) once
  for (int k = 0; k < 8; ++k) ASSERT_TRUE(source->next(frame, timestamp));
  (void)testing::internal::GetCapturedStdout();
  EXPECT_EQ(allocations_per_run(*source, 20), 0);
}

TEST(CaptureAllocation, TheCounterCounts) {
  const long before = g_allocations.load();
  int* volatile p = new int(3);  // volatile: the pair may not be elided
  delete p;
  EXPECT_EQ(g_allocations.load() - before, 1);
}

}  // namespace
}  // namespace stfx
