// stfx run end to end: --hash replays (the same lines twice and with any
// thread count), -o writing a video of every frame, refusing to overwrite
// without --force, exit 2 for a missing or broken config (with the
// FILE:LINE:COLUMN message), --source overriding the config's source and
// --duration stopping at that much virtual time.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "io/format.h"
#include "test_support.h"

namespace stfx {
namespace {

namespace fs = std::filesystem;

const char* const kPiece = R"(
[source]
spec = "virtual:shapes?size=64x48&fps=30"
[buffer]
frames = 24
[[scene]]
name = "ramp"
effect = "time-map"
duration = 0.5
transition = 0.25
[scene.time_map]
generator = "radial"
[[scene]]
name = "lean"
effect = "planes"
duration = 0.5
[scene.planes]
front = { age = 8, tilt_x = 12 }
)";

const char* const kNoise = "virtual:noise?size=64x48&fps=30";

std::string sh(const std::string& s) {
  return "'" + s + "'";
}

// The "frame N HASH" lines of an output, in order.
std::vector<std::string> hash_lines(const std::string& output) {
  std::vector<std::string> lines;
  std::istringstream in(output);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("frame ", 0) == 0) lines.push_back(line);
  }
  return lines;
}

class CliRun : public testing::Test {
 protected:
  void SetUp() override {
    config_ = dir_.file("piece.toml");
    test::write_file(config_, kPiece);
  }
  test::CommandResult run(const std::string& arguments) {
    return test::run_stfx("run " + sh(config_) + " " + arguments);
  }
  test::ScratchDir dir_;
  std::string config_;
};

TEST_F(CliRun, HashPrintsOneLinePerFrameAndReplaysIdentically) {
  const auto first = run("--virtual-clock --frames 30 --hash -q");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::vector<std::string> lines = hash_lines(first.output);
  ASSERT_EQ(lines.size(), 30U) << first.output;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    std::istringstream in(lines[k]);
    std::string word;
    std::size_t index = 0;
    std::string hash;
    in >> word >> index >> hash;
    EXPECT_EQ(index, k) << lines[k];
    EXPECT_EQ(hash.size(), 16U) << lines[k];
    EXPECT_EQ(hash.find_first_not_of("0123456789abcdef"), std::string::npos) << lines[k];
  }
  // -q: nothing but the hash lines.
  std::size_t line_count = 0;
  for (char c : first.output) line_count += c == '\n' ? 1 : 0;
  EXPECT_EQ(line_count, 30U) << first.output;

  const auto second = run("--virtual-clock --frames 30 --hash -q");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_EQ(hash_lines(second.output), lines);

  const auto one = run("--virtual-clock --frames 30 --hash -q --threads 1");
  const auto two = run("--virtual-clock --frames 30 --hash -q --threads 2");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  ASSERT_EQ(two.exit_code, 0) << two.output;
  EXPECT_EQ(hash_lines(one.output), lines);
  EXPECT_EQ(hash_lines(two.output), lines);
}

std::size_t frames_in_video(const std::string& path, FrameFormat& format) {
  auto reader = open_reader(path, {});
  EXPECT_TRUE(reader) << reader.error().message;
  if (!reader) return 0;
  format = reader.value()->info().format;
  Frame frame;
  frame.allocate(format);
  std::size_t count = 0;
  while (true) {
    auto more = reader.value()->read(frame);
    EXPECT_TRUE(more) << more.error().message;
    if (!more || !*more) break;
    ++count;
  }
  return count;
}

TEST_F(CliRun, OutputWritesAVideoOfEveryFrame) {
  const std::string out = dir_.file("out.mp4");
  const auto result = run("--virtual-clock --frames 30 -q -o " + sh(out));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  ASSERT_TRUE(fs::exists(out));
  FrameFormat format;
  EXPECT_EQ(frames_in_video(out, format), 30U);
  EXPECT_EQ(format.width, 64);
  EXPECT_EQ(format.height, 48);
}

TEST_F(CliRun, AnExistingOutputNeedsForce) {
  const std::string out = dir_.file("out.mp4");
  test::write_file(out, "not a video");
  const auto refused = run("--virtual-clock --frames 30 -q -o " + sh(out));
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_EQ(test::read_file(out), "not a video");
  EXPECT_EQ(dir_.entries(), (std::vector<std::string>{"out.mp4", "piece.toml"})) << "a temporary was left";

  const auto forced = run("--virtual-clock --frames 30 -q --force -o " + sh(out));
  ASSERT_EQ(forced.exit_code, 0) << forced.output;
  FrameFormat format;
  EXPECT_EQ(frames_in_video(out, format), 30U);
}

TEST_F(CliRun, AMissingConfigIsExit2) {
  const std::string missing = dir_.file("missing.toml");
  const auto result = test::run_stfx("run " + sh(missing) + " --virtual-clock --frames 3 -q");
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find(missing + ": no such file"), std::string::npos) << result.output;
}

// --presence takes the config's presence modes, by the same spellings; an
// unknown one is refused before a frame is shown.
TEST_F(CliRun, AnUnknownPresenceModeIsExit2) {
  const auto result = run("--virtual-clock --frames 3 --hash -q --presence sonar");
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("--presence: sonar not in {none,tracker,osc,script}"), std::string::npos)
      << result.output;
  EXPECT_TRUE(hash_lines(result.output).empty());
  const auto none = run("--virtual-clock --frames 3 --hash -q --presence none");
  EXPECT_EQ(none.exit_code, 0) << none.output;
  EXPECT_EQ(hash_lines(none.output).size(), 3U);
}

TEST_F(CliRun, ABrokenConfigIsExit2WithFileLineColumn) {
  test::write_file(config_, "[buffer]\nframes = \"many\"\n");
  const auto result = run("--virtual-clock --frames 3 -q");
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find(config_ + ":2:10: buffer.frames: got a string"), std::string::npos) << result.output;
  EXPECT_TRUE(hash_lines(result.output).empty());

  test::write_file(config_, "[buffer\nframes = 3\n");
  const auto syntax = run("--virtual-clock --frames 3 -q");
  EXPECT_EQ(syntax.exit_code, 2) << syntax.output;
  EXPECT_NE(syntax.output.find(config_ + ":1:"), std::string::npos) << syntax.output;
}

TEST_F(CliRun, SourceOverridesTheConfigsSource) {
  const auto configured = run("--virtual-clock --frames 10 --hash -q");
  const auto overridden = run("--virtual-clock --frames 10 --hash -q --source " + sh(kNoise));
  ASSERT_EQ(configured.exit_code, 0) << configured.output;
  ASSERT_EQ(overridden.exit_code, 0) << overridden.output;
  ASSERT_EQ(hash_lines(overridden.output).size(), 10U);

  // The same as a config naming that source.
  std::string text = kPiece;
  text.replace(text.find("virtual:shapes?size=64x48&fps=30"), std::string("virtual:shapes?size=64x48&fps=30").size(),
               kNoise);
  const std::string noise_config = dir_.file("noise.toml");
  test::write_file(noise_config, text);
  const auto reference = test::run_stfx("run " + sh(noise_config) + " --virtual-clock --frames 10 --hash -q");
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  EXPECT_EQ(hash_lines(overridden.output), hash_lines(reference.output));
  EXPECT_NE(hash_lines(overridden.output), hash_lines(configured.output));

  const auto bad = run("--virtual-clock --frames 10 -q --source 'virtual:nothing'");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

TEST_F(CliRun, DurationStopsAfterThatMuchVirtualTime) {
  const auto second = run("--virtual-clock --duration 1s --hash -q");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  const std::vector<std::string> lines = hash_lines(second.output);
  EXPECT_EQ(lines.size(), 30U) << second.output;
  // The same frames as --frames 30.
  EXPECT_EQ(lines, hash_lines(run("--virtual-clock --frames 30 --hash -q").output));

  EXPECT_EQ(hash_lines(run("--virtual-clock --duration 500ms --hash -q").output).size(), 15U);
  EXPECT_EQ(hash_lines(run("--virtual-clock --duration 2 --hash -q").output).size(), 60U);

  const auto bad = run("--virtual-clock --duration soon -q");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

}  // namespace
}  // namespace stfx

namespace stfx {
namespace {

// --scene plays one scene alone, named or by index, as a piece holding only
// it would; --start jumps into the playlist.
TEST_F(CliRun, SceneSolosOneSceneAndStartJumpsIntoThePlaylist) {
  const std::string solo_config = dir_.file("solo.toml");
  const std::string text = kPiece;
  test::write_file(solo_config, text.substr(0, text.find("[[scene]]")) + text.substr(text.rfind("[[scene]]")));
  const auto reference = test::run_stfx("run " + sh(solo_config) + " --virtual-clock --frames 20 --hash -q");
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  const auto by_name = run("--virtual-clock --frames 20 --hash -q --scene lean");
  const auto by_index = run("--virtual-clock --frames 20 --hash -q --scene 1");
  ASSERT_EQ(by_name.exit_code, 0) << by_name.output;
  EXPECT_EQ(hash_lines(by_name.output), hash_lines(reference.output));
  EXPECT_EQ(hash_lines(by_index.output), hash_lines(reference.output));
  const auto unknown = run("--virtual-clock --frames 2 --scene nope");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("--scene nope"), std::string::npos) << unknown.output;
  EXPECT_NE(unknown.output.find("0 ramp, 1 lean"), std::string::npos) << unknown.output;

  // Two scenes of 2 s without transitions: at --start 2s the playlist is in
  // the second, so the first second of frames is that scene's, as played alone.
  const std::string two = dir_.file("two.toml");
  const std::string lean_only = dir_.file("lean.toml");
  const std::string head = "[source]\nspec = \"virtual:shapes?size=64x48&fps=30\"\n[buffer]\nframes = 24\n";
  const std::string plain_scene =
      "[[scene]]\nname = \"plain\"\neffect = \"passthrough\"\nduration = 2\ntransition = 0\n";
  const std::string lean_scene =
      "[[scene]]\nname = \"lean\"\neffect = \"planes\"\nduration = 2\ntransition = 0\n"
      "[scene.planes]\nfront = { age = 8, tilt_x = 12 }\n";
  test::write_file(two, head + plain_scene + lean_scene);
  test::write_file(lean_only, head + lean_scene);
  const auto from_zero = test::run_stfx("run " + sh(two) + " --virtual-clock --frames 30 --hash -q");
  const auto started = test::run_stfx("run " + sh(two) + " --virtual-clock --frames 30 --hash -q --start 2s");
  const auto alone = test::run_stfx("run " + sh(lean_only) + " --virtual-clock --frames 30 --hash -q");
  ASSERT_EQ(started.exit_code, 0) << started.output;
  ASSERT_EQ(hash_lines(started.output).size(), 30U);
  EXPECT_EQ(hash_lines(started.output), hash_lines(alone.output));
  EXPECT_NE(hash_lines(started.output), hash_lines(from_zero.output));
  const auto bad = test::run_stfx("run " + sh(two) + " --frames 2 --start soon");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--start"), std::string::npos) << bad.output;
}

// A newcomer's first run with nothing to show it: without a display, one line
// says how to see or record it; with -o or --hash, nothing is said.
TEST_F(CliRun, ANewcomersFirstRunSaysHowToSeeIt) {
  const auto bare = test::run_command("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(STFX_CLI) + " run " +
                                      sh(config_) + " --virtual-clock --count 3");
  ASSERT_EQ(bare.exit_code, 0) << bare.output;
  EXPECT_NE(bare.output.find("nothing shows this run: add --present window"), std::string::npos) << bare.output;
  const auto hashed = test::run_command("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(STFX_CLI) + " run " +
                                        sh(config_) + " --virtual-clock --count 3 --hash");
  EXPECT_EQ(hashed.output.find("nothing shows this run"), std::string::npos) << hashed.output;
}

// An unwritable status file is said once, and the run goes on.
TEST_F(CliRun, AnUnwritableStatusFileIsSaidOnce) {
  test::write_file(config_, std::string(kPiece) + "[output]\nstatus_file = \"/proc/stfx-cannot/status.txt\"\n");
  const auto result =
      run("--count 45 --threads 1");  // 1.5 s on the wall clock: the status line is written once a second
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const std::string said = "output.status_file /proc/stfx-cannot/status.txt: cannot write it";
  const auto first = result.output.find(said);
  ASSERT_NE(first, std::string::npos) << result.output;
  EXPECT_EQ(result.output.find(said, first + 1), std::string::npos) << result.output;
}

}  // namespace
}  // namespace stfx
