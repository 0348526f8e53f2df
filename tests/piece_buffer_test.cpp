// A piece's rolling buffer lives in its renderer: the piece's intake pushes
// what buffer.step and buffer.prefill keep (one slice per kept frame), the
// effects sample it through the Renderer interface, and a hot reload keeps
// it when the buffer's shape did not change. Checked by the ages the
// effects show on coded frames (channel 0 = 8 x the push index).
#include <gtest/gtest.h>

#include <string>

#include "control/config.h"
#include "control/piece.h"
#include "live_fixtures.h"

namespace stfx {
namespace {

using namespace live_test;

// Forwards to the software renderer and counts what the piece asks of it.
class CountingRenderer final : public Renderer {
 public:
  [[nodiscard]] const char* name() const override { return "counting"; }
  Result<void> allocate(const PlaneLayout& layout, int capacity) override {
    ++allocations;
    return inner.allocate(layout, capacity);
  }
  Result<void> push(const std::uint8_t* pixels) override {
    ++pushes;
    return inner.push(pixels);
  }
  [[nodiscard]] int depth() const override { return inner.depth(); }
  [[nodiscard]] int capacity() const override { return inner.capacity(); }
  Result<void> resample(const Plane& plane, const SampleSettings& settings, Image& out) override {
    ++samples;
    return inner.resample(plane, settings, out);
  }
  Result<void> sample_delays(const DelayRequest& request, Image& out) override {
    ++samples;
    return inner.sample_delays(request, out);
  }
  SoftwareRenderer inner;
  int allocations = 0;
  int pushes = 0;
  int samples = 0;
};

std::string plane_piece(int frames, int step, bool prefill, int age) {
  return "[buffer]\nframes = " + std::to_string(frames) + "\nstep = " + std::to_string(step) +
         "\nprefill = " + (prefill ? "true" : "false") +
         "\n[[scene]]\neffect = \"planes\"\n[scene.planes]\nfront = { age = " + std::to_string(age) + " }\n";
}

std::unique_ptr<Piece> make_piece(const std::string& toml, Renderer& renderer) {
  auto config = parse_config(toml, "piece.toml");
  EXPECT_TRUE(config) << config.error().message;
  if (!config) return nullptr;
  config->render.threads = 1;
  auto piece = Piece::create(*config, rgb(kW, kH), renderer);
  EXPECT_TRUE(piece) << piece.error().message;
  return piece ? std::move(piece.value()) : nullptr;
}

// The push index an output frame shows (its channel 0 code).
int shown(Piece& piece) {
  Frame out;
  out.allocate(rgb(kW, kH));
  const FrameReport report = piece.render(0.0, 1.0 / 30.0, LocalTime{}, PresenceSnapshot{}, out);
  EXPECT_FALSE(report.failure) << report.failure->message;
  expect_space_codes(out);
  return at(out, 5, 5, 0) / 8;
}

TEST(PieceBuffer, StepKeepsEveryKthFrameOneSliceEach) {
  CountingRenderer renderer;
  auto piece = make_piece(plane_piece(16, 2, false, 3), renderer);
  ASSERT_TRUE(piece);
  EXPECT_EQ(renderer.allocations, 0) << "create() does not touch the renderer";
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(piece->ingest(coded_frame(k)));
    const int newest_kept = k - k % 2;
    // Age 3 in kept frames is 6 input frames back; before that, the oldest held.
    EXPECT_EQ(shown(*piece), std::max(0, newest_kept - 6)) << "after input frame " << k;
  }
  EXPECT_EQ(renderer.allocations, 1);
  EXPECT_EQ(renderer.pushes, 10);
  EXPECT_EQ(renderer.samples, 20);
  EXPECT_EQ(piece->buffer_fill(), 10);
  EXPECT_EQ(piece->buffer_capacity(), 16);
}

TEST(PieceBuffer, PrefillShowsTheFirstFrameAtEveryAge) {
  CountingRenderer renderer;
  auto piece = make_piece(plane_piece(16, 1, true, 10), renderer);
  ASSERT_TRUE(piece);
  ASSERT_TRUE(piece->ingest(coded_frame(5)));
  EXPECT_EQ(renderer.pushes, 16);
  EXPECT_EQ(piece->buffer_fill(), 16);
  EXPECT_EQ(shown(*piece), 5);
  for (int k = 6; k < 12; ++k) ASSERT_TRUE(piece->ingest(coded_frame(k)));
  EXPECT_EQ(shown(*piece), 5) << "age 10 still reaches the prefilled frames";
  for (int k = 12; k < 20; ++k) ASSERT_TRUE(piece->ingest(coded_frame(k)));
  EXPECT_EQ(shown(*piece), 9);
  EXPECT_EQ(renderer.pushes, 16 + 14) << "one slice per frame after the prefill";
}

TEST(PieceBuffer, AReloadOfTheSameShapeKeepsThePastAndAnotherShapeStartsOver) {
  CountingRenderer renderer;
  auto first = make_piece(plane_piece(16, 1, false, 4), renderer);
  ASSERT_TRUE(first);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(first->ingest(coded_frame(k)));
  EXPECT_EQ(shown(*first), 5);

  // An edit of the effect only: the same buffer, the past intact.
  auto same_shape = make_piece(plane_piece(16, 1, false, 7), renderer);
  ASSERT_TRUE(same_shape);
  ASSERT_TRUE(same_shape->adopt_buffer(*first));
  EXPECT_EQ(same_shape->buffer_fill(), 10);
  EXPECT_EQ(shown(*same_shape), 2);
  ASSERT_TRUE(same_shape->ingest(coded_frame(10)));
  EXPECT_EQ(shown(*same_shape), 3);
  EXPECT_EQ(renderer.allocations, 1);

  // A longer buffer: allocated again at the next frame, prefilled from it.
  auto longer = make_piece(plane_piece(24, 1, true, 7), renderer);
  ASSERT_TRUE(longer);
  EXPECT_FALSE(longer->adopt_buffer(*same_shape));
  EXPECT_EQ(longer->buffer_fill(), 0);
  ASSERT_TRUE(longer->ingest(coded_frame(11)));
  EXPECT_EQ(renderer.allocations, 2);
  EXPECT_EQ(longer->buffer_fill(), 24);
  EXPECT_EQ(shown(*longer), 11);
}

TEST(PieceBuffer, TheBufferCountsAgainstTheMemoryBudget) {
  SoftwareRenderer renderer;
  auto config = parse_config(plane_piece(100, 1, true, 0), "piece.toml");
  ASSERT_TRUE(config);
  const std::uint64_t ring = 100ULL * kW * kH * 3;
  auto refused = Piece::create(*config, rgb(kW, kH), renderer, ring / 2);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("rolling buffer"), std::string::npos) << refused.error().message;
  EXPECT_TRUE(Piece::create(*config, rgb(kW, kH), renderer, 2 * ring + (1 << 20)));
}

}  // namespace
}  // namespace stfx
