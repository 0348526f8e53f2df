// Deterministic replay: every shipped piece, run under the virtual clock on a
// small virtual source, gives the same frames as when its golden hashes were
// recorded (tests/data/golden/PIECE.txt), with one thread and with two.
// The hashes pin the exact pixels: a change in an effect, the timeline, the
// sources or the sampler shows up here. After an intended change, regenerate
// with STFX_UPDATE_GOLDEN=1 and review the pictures (scripts/run.sh demo).
#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <ostream>
#include <sstream>
#include <string>

#include "test_support.h"

namespace stfx {
namespace {

struct Piece {
  const char* name;
  const char* source;
  int frames;
  std::vector<int> checked;  // output frames whose hashes are kept
};

// Checked frames fall into different scenes of each piece (30 fps: thesis
// effects change scene every 6-12 s).
const Piece kPieces[] = {
    {"liquid-time", "virtual:walker?size=160x90&fps=30", 150, {0, 40, 80, 149}},
    {"slit-scan", "virtual:shapes?size=160x90&fps=30", 1300, {0, 300, 700, 1299}},
    {"thesis-effects", "virtual:shapes?size=160x90&fps=30", 2400, {0, 250, 500, 800, 1100, 1500, 1900, 2399}},
};

// Test names show the piece, not the struct's bytes.
void PrintTo(const Piece& piece, std::ostream* os) {
  *os << piece.name;
}

std::string run_piece(const Piece& piece, int threads) {
  const auto result = test::run_stfx("run " + test::source_path(std::string("config/") + piece.name + ".toml") +
                                     " --source '" + piece.source + "' --virtual-clock --frames " +
                                     std::to_string(piece.frames) + " --hash -q --threads " + std::to_string(threads));
  EXPECT_EQ(result.exit_code, 0) << result.output;
  return result.output;
}

class GoldenReplay : public ::testing::TestWithParam<Piece> {};

TEST_P(GoldenReplay, MatchesTheRecordedHashesOnOneAndTwoThreads) {
  const Piece& piece = GetParam();
  const auto one = test::frame_hashes(run_piece(piece, 1));
  const auto two = test::frame_hashes(run_piece(piece, 2));
  ASSERT_EQ(one.size(), static_cast<std::size_t>(piece.frames));
  EXPECT_EQ(one, two) << "the output depends on the thread count";

  std::ostringstream recorded;
  for (int k : piece.checked) recorded << "frame " << k << " " << one.at(k) << "\n";
  const std::string golden_path = test::source_path(std::string("tests/data/golden/") + piece.name + ".txt");
  if (std::getenv("STFX_UPDATE_GOLDEN") != nullptr) {
    test::write_file(golden_path, recorded.str());
    GTEST_SKIP() << "golden hashes written to " << golden_path;
  }
  const std::string golden = test::read_file(golden_path);
  ASSERT_FALSE(golden.empty()) << golden_path << " is missing; record it with STFX_UPDATE_GOLDEN=1";
  const auto expected = test::frame_hashes(golden);
  ASSERT_EQ(expected.size(), piece.checked.size());
  for (const auto& [k, hash] : expected) EXPECT_EQ(one.at(k), hash) << piece.name << " frame " << k;
}

// What an arm CPU runs (the portable kernels alone, STFX_KERNELS=portable)
// gives the recorded hashes too: the hand-written x86 kernels are held to
// the portable kernels' bytes (linear is integer arithmetic in both; a fused
// multiply-add in the float blend they had once moved a pixel of
// thesis-effects frame 1900).
TEST_P(GoldenReplay, ThePortableKernelsGiveTheRecordedHashes) {
  const Piece& piece = GetParam();
  ASSERT_EQ(setenv("STFX_KERNELS", "portable", 1), 0);
  const auto portable = test::frame_hashes(run_piece(piece, 2));
  unsetenv("STFX_KERNELS");
  ASSERT_EQ(portable.size(), static_cast<std::size_t>(piece.frames));
  const std::string golden_path = test::source_path(std::string("tests/data/golden/") + piece.name + ".txt");
  const auto expected = test::frame_hashes(test::read_file(golden_path));
  ASSERT_EQ(expected.size(), piece.checked.size()) << golden_path;
  for (const auto& [k, hash] : expected) EXPECT_EQ(portable.at(k), hash) << piece.name << " frame " << k;
}

INSTANTIATE_TEST_SUITE_P(Pieces, GoldenReplay, ::testing::ValuesIn(kPieces),
                         [](const ::testing::TestParamInfo<Piece>& param_info) {
                           std::string name = param_info.param.name;
                           for (char& c : name) {
                             if (c == '-') c = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace stfx
