// stfx config check / dump end to end: exit codes, the one-line errors naming
// FILE:LINE:COLUMN, and a dump that checks ok again.
#include <gtest/gtest.h>

#include <string>

#include "test_support.h"

namespace stfx {
namespace {

const char* const kPiece = R"(# a small piece
[source]
spec = "virtual:walker?size=320x180&fps=25"

[buffer]
frames = 90

[[scene]]
name = "sweep"
effect = "planes"
duration = "2m"
[scene.planes]
front = { age = 30, tilt_x = 60 }
[[scene.animate]]
param = "front.tilt_x"
keys = [[0, 0], [60, 80]]

[[scene]]
name = "pond"
effect = "liquid-time"
[scene.liquid]
radius = 0.2
relax = "3s"

[schedule]
open = ["10:00-18:00"]
idle = "pond"
)";

TEST(CliConfig, CheckOk) {
  test::ScratchDir dir;
  const std::string file = dir.file("piece.toml");
  test::write_file(file, kPiece);
  const auto result = test::run_stfx("config check " + file);
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_EQ(result.output, file + ": ok (2 scenes)\n");

  const std::string empty = dir.file("empty.toml");
  test::write_file(empty, "");
  const auto one = test::run_stfx("config check " + empty);
  EXPECT_EQ(one.exit_code, 0) << one.output;
  EXPECT_EQ(one.output, empty + ": ok (1 scene)\n");
}

struct Broken {
  const char* text;
  const char* message;  // after "stfx: FILE:"
};

TEST(CliConfig, BrokenFilesExitTwoWithOneLine) {
  const Broken cases[] = {
      {"[[scene]]\n[[scene]]\n[scene.liquid]\nradius = 1.5\n",
       "4:10: scene[1].liquid.radius: 1.5 is out of range (expected 0..1)"},
      {"[buffer]\nframs = 3\n", "2:1: buffer.frams: unknown key (expected one of frames, step or prefill)"},
      {"[buffer]\nframes = \"x\"\n", "2:10: buffer.frames: got a string (expected an integer 2..4096)"},
      {"[render]\ninterpolation = \"fast\"\n",
       "2:17: render.interpolation: \"fast\" is not a choice (expected nearest, linear or cubic)"},
      {"[[scene]]\nduration = 5\ntransition = \"6s\"\n",
       "3:14: scene[0].transition: 6 is longer than the duration 5 (expected 0..5)"},
      {"[buffer\n", "1:8: TOML syntax error: "},
  };
  test::ScratchDir dir;
  int k = 0;
  for (const Broken& broken : cases) {
    const std::string file = dir.file("broken" + std::to_string(k++) + ".toml");
    test::write_file(file, broken.text);
    const auto result = test::run_stfx("config check " + file);
    EXPECT_EQ(result.exit_code, 2) << result.output;
    const std::string expected = "stfx: " + file + ":" + broken.message;
    EXPECT_EQ(result.output.substr(0, expected.size()), expected) << result.output;
    EXPECT_EQ(result.output.find('\n'), result.output.size() - 1) << "not one line: " << result.output;
    if (k == 1) {
      const auto dumped = test::run_stfx("config dump " + file);
      EXPECT_EQ(dumped.exit_code, 2) << dumped.output;
      EXPECT_EQ(dumped.output.substr(0, expected.size()), expected) << dumped.output;
    }
  }
}

TEST(CliConfig, MissingFileExitsTwo) {
  test::ScratchDir dir;
  const auto result = test::run_stfx("config check " + dir.file("absent.toml"));
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_EQ(result.output, "stfx: " + dir.file("absent.toml") + ": no such file\n");
  EXPECT_EQ(test::run_stfx("config check").exit_code, 2);
}

TEST(CliConfig, DumpChecksOkAgainAndIsStable) {
  test::ScratchDir dir;
  const std::string file = dir.file("piece.toml");
  test::write_file(file, kPiece);
  const auto dumped = test::run_stfx("config dump " + file);
  ASSERT_EQ(dumped.exit_code, 0) << dumped.output;
  EXPECT_NE(dumped.output.find("front = { age = 30.0, tilt_x = 60.0, tilt_y = 0.0 }"), std::string::npos)
      << dumped.output;
  EXPECT_NE(dumped.output.find("duration = 120.0"), std::string::npos) << dumped.output;
  EXPECT_NE(dumped.output.find("relax = 3.0"), std::string::npos) << dumped.output;

  // In another folder: the dump holds absolute paths and every default.
  const std::string copy = dir.file("copy.toml");
  test::write_file(copy, dumped.output);
  const auto check = test::run_stfx("config check " + copy);
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_EQ(check.output, copy + ": ok (2 scenes)\n");
  const auto again = test::run_stfx("config dump " + copy);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  // Only the comment naming the file differs.
  const auto body = [](const std::string& text) { return text.substr(text.find('\n')); };
  EXPECT_EQ(body(again.output), body(dumped.output));
}

}  // namespace
}  // namespace stfx
