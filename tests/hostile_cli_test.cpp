// Hostile and careless use of the CLI (issue 15 B): absurd thread counts, full
// disks, signals mid-render, outputs over inputs, oversized frames. Each ends in
// one clear line, the exit code of its kind (README's table) and nothing left
// behind.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "test_support.h"

namespace stfx {
namespace {

namespace fs = std::filesystem;
using test::run_command;
using test::run_stfx;
using test::ScratchDir;
using ::testing::HasSubstr;

const std::string kClip = test::source_path("tests/data/media/car-detection.mp4");
constexpr const char* kPlane = "--front '-0.5,-0.5,0;1,0,0;0,1,0'";

// Names in `dir` that are temporaries (hidden ".NAME.stfx-part-PID.EXT").
std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.find(".stfx-part-") != std::string::npos) found.push_back(it->path().string());
  }
  return found;
}

TEST(HostileCli, AbsurdThreadCountsAreRefused) {
  ScratchDir dir;
  const std::string config = test::source_path("config/liquid-time.toml");
  for (const std::string threads : {"100000", "-2", "257"}) {
    for (const std::string& command : {"render " + kClip + " " + kPlane + " -o " + dir.file("o.png"),
                                       "view " + kClip + " -o " + dir.file("v.png"), "run " + config + " --frames 1"}) {
      const auto result = run_stfx(command + " --threads " + threads);
      EXPECT_EQ(result.exit_code, 2) << command << " --threads " + threads << "\n" << result.output;
      EXPECT_THAT(result.output, HasSubstr("--threads")) << command;
    }
  }
  EXPECT_TRUE(dir.entries().empty());
}

// A full disk, simulated without privileges: a file size limit (ulimit -f;
// SIGXFSZ ignored, so writes fail with EFBIG as on ENOSPC). Every writer reports
// it (exit 3) and leaves no partial file, temporary or final.
TEST(HostileCli, WriteErrorsAreReportedForEveryFormat) {
  ScratchDir dir;
  const std::string limit = "trap '' XFSZ; ulimit -f 8; ";  // 8 KiB
  const std::vector<std::string> outputs = {"one.png", "seq/%04d.png", "one.tif", "one.exr", "one.jpg",
                                            "out.mp4", "out.mkv",      "out.y4m", "out.raw"};
  fs::create_directories(dir.path() / "seq");
  ScratchDir scripts;
  for (const std::string& name : outputs) {
    const bool one_frame = name.find("one.") == 0;
    const std::string script = scripts.file("write.sh");
    test::write_file(script, limit + STFX_CLI + " render " + kClip + " " + kPlane +
                                 (one_frame ? "" : " --back '-0.5,-0.5,20;1,0,0;0,1,0' --slices 12") +
                                 " --frames 0:30 -o " + dir.file(name) + "\n");
    const auto result = run_command("bash " + script);
    EXPECT_EQ(result.exit_code, 3) << name << "\n" << result.output;
    EXPECT_THAT(result.output, HasSubstr(name.find('%') != std::string::npos ? "seq/" : name)) << name;
    EXPECT_THAT(leftovers(dir.path()), ::testing::IsEmpty()) << name;
  }
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"seq"});
  EXPECT_TRUE(fs::is_empty(dir.path() / "seq"));

  // view and run write through the same writers.
  test::write_file(scripts.file("view.sh"),
                   limit + STFX_CLI + " view " + kClip + " --frames 0:20 -o " + dir.file("view.png") + "\n");
  const auto view = run_command("bash " + scripts.file("view.sh"));
  EXPECT_EQ(view.exit_code, 3) << view.output;
  // The virtual scene's frames compress well: 1 KiB.
  test::write_file(scripts.file("run.sh"), "trap '' XFSZ; ulimit -f 1; " + std::string(STFX_CLI) + " run " +
                                               test::source_path("config/liquid-time.toml") +
                                               " --virtual-clock --frames 3 -q -o " + dir.file("seq/%04d.png") + "\n");
  const auto run = run_command("bash " + scripts.file("run.sh"));
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_TRUE(fs::is_empty(dir.path() / "seq")) << "run left frames of a failed write";
  EXPECT_FALSE(fs::exists(dir.file("view.png")));
  EXPECT_THAT(leftovers(dir.path()), ::testing::IsEmpty());
}

// SIGTERM or SIGINT during a render: exit 128 + signal, every temporary
// frame of the sequence removed, nothing in place of the output.
TEST(HostileCli, SignalsDuringRenderLeaveNothing) {
  for (const std::string signal : {"TERM", "INT"}) {
    ScratchDir dir;
    ScratchDir scripts;
    // Started in the background (job control on: a background job of a
    // script would otherwise ignore SIGINT); the signal goes once
    // temporaries exist.
    const std::string script = scripts.file("signal.sh");
    test::write_file(script, "set -m\n" + std::string(STFX_CLI) + " render " + kClip + " " + kPlane +
                                 " --back '-0.5,-0.5,250;1,0,0;0,1,0' --slices 4000 --interp cubic --threads 1 -o " +
                                 dir.file("%05d.png") + " &\npid=$!\nfor i in $(seq 300); do ls -a " +
                                 dir.path().string() + " | grep -q stfx-part && break; sleep 0.1; done\nkill -" +
                                 signal + " $pid\nwait $pid\necho exit=$?\n");
    const auto result = run_command("bash " + script);
    const int expected = signal == "TERM" ? 143 : 130;
    EXPECT_THAT(result.output, HasSubstr("exit=" + std::to_string(expected))) << result.output;
    EXPECT_THAT(result.output, HasSubstr("interrupted by SIG" + signal));
    EXPECT_TRUE(dir.entries().empty()) << "left: " << dir.entries().size() << " files";
  }
}

TEST(HostileCli, OutputsNeverReplaceTheInput) {
  ScratchDir dir;
  const std::string copy = dir.file("clip.mp4");
  fs::copy_file(kClip, copy);
  const auto before = test::read_file(copy);
  for (const std::string& output : {copy, dir.path().string() + "/./clip.mp4"}) {
    const auto result = run_stfx("render " + copy + " " + kPlane + " --frames 0:3 --force -o " + output);
    EXPECT_EQ(result.exit_code, 2) << result.output;
    EXPECT_THAT(result.output, HasSubstr("would destroy the input"));
  }
  // A sequence over the frames it reads.
  fs::create_directories(dir.path() / "frames");
  ASSERT_EQ(run_stfx("render " + copy + " " + kPlane + " --back '-0.5,-0.5,3;1,0,0;0,1,0' --slices 4 --frames 0:4 -o " +
                     dir.file("frames/%04d.png"))
                .exit_code,
            0);
  const auto over =
      run_stfx("render " + dir.file("frames/%04d.png") + " " + kPlane + " --force -o " + dir.file("frames/%04d.png"));
  EXPECT_EQ(over.exit_code, 2) << over.output;
  const auto into =
      run_stfx("render " + dir.file("frames") + " " + kPlane + " --force -o " + dir.file("frames/%04d.png"));
  EXPECT_EQ(into.exit_code, 2) << into.output;
  EXPECT_EQ(test::read_file(copy), before);
  // run's replayed file.
  const auto replay = run_stfx("run " + test::source_path("config/liquid-time.toml") + " --source file:" + copy +
                               " --virtual-clock --frames 3 -q --force -o " + copy);
  EXPECT_EQ(replay.exit_code, 2) << replay.output;
  EXPECT_THAT(replay.output, HasSubstr("would destroy the input"));
  EXPECT_EQ(test::read_file(copy), before);
  // --save-planes onto the output, or onto the input.
  const auto planes_on_output = run_stfx("render " + copy + " " + kPlane + " --frames 0:3 -o " + dir.file("x.png") +
                                         " --save-planes " + dir.file("x.png"));
  EXPECT_EQ(planes_on_output.exit_code, 2) << planes_on_output.output;
  EXPECT_FALSE(fs::exists(dir.file("x.png")));
}

// A sequence written over a longer one (--force) leaves no old frames after it.
TEST(HostileCli, ShorterSequenceReplacesALongerOne) {
  ScratchDir dir;
  const std::string pattern = dir.file("%04d.png");
  const std::string sweep = std::string(kPlane) + " --back '-0.5,-0.5,9;1,0,0;0,1,0' --frames 0:10";
  ASSERT_EQ(run_stfx("render " + kClip + " " + sweep + " --slices 10 -o " + pattern).exit_code, 0);
  ASSERT_EQ(dir.entries().size(), 10U);
  const auto again = run_stfx("render " + kClip + " " + sweep + " --slices 4 --force -o " + pattern);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"0000.png", "0001.png", "0002.png", "0003.png"}));
}

// --save-planes is written only with a successful render; --slices 0 is an error.
TEST(HostileCli, SavePlanesOnlyWithASuccessfulRender) {
  ScratchDir dir;
  const auto failed = run_stfx("render " + kClip + " " + kPlane + " --frames 0:3 -o " + dir.file("out.unknown") +
                               " --save-planes " + dir.file("p.plane"));
  EXPECT_EQ(failed.exit_code, 2) << failed.output;
  EXPECT_FALSE(fs::exists(dir.file("p.plane")));
  const auto zero = run_stfx("render " + kClip + " " + kPlane + " --slices 0 -o " + dir.file("z.png"));
  EXPECT_EQ(zero.exit_code, 2) << zero.output;
  EXPECT_THAT(zero.output, HasSubstr("--slices 0: must be at least 1"));
  const auto saved = run_stfx("render " + kClip + " " + kPlane + " --frames 0:3 -o " + dir.file("ok.png") +
                              " --save-planes " + dir.file("p.plane"));
  ASSERT_EQ(saved.exit_code, 0) << saved.output;
  EXPECT_TRUE(fs::exists(dir.file("p.plane")));
  EXPECT_THAT(saved.output, HasSubstr("wrote 1 frame of"));
  EXPECT_THAT(saved.output, HasSubstr("(from 3 input frames)"));
}

// Frame sizes from arguments are checked against the budget before anything
// is allocated or loaded.
TEST(HostileCli, HugeOutputFramesAreCheckedAgainstTheBudget) {
  ScratchDir dir;
  const auto result = run_stfx("render " + kClip + " " + kPlane +
                               " --frames 0:2 --size 32768x32768 --memory-budget 1G -o " + dir.file("big.png"));
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("budget"));
  EXPECT_THAT(result.output, HasSubstr("32768x32768"));
  EXPECT_TRUE(dir.entries().empty());
  const auto run = run_stfx("run " + test::source_path("config/liquid-time.toml") +
                            " --virtual-clock --frames 2 -q --memory-budget 1M");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("budget"));
  const auto bad = run_stfx("run " + test::source_path("config/liquid-time.toml") + " --memory-budget lots");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr("--memory-budget"));
}

}  // namespace
}  // namespace stfx

namespace stfx {
namespace {

// What a bad file holds is never echoed raw: one line, control bytes as \xNN.
TEST(HostileCli, BadBytesAreEscapedInMessages) {
  ScratchDir dir;
  const std::string planes = dir.file("bad.plane");
  static const char kBad[] = "num_planes 1\nstart_plane 0\nnor\x1b[2Jmal\0x 0 0 1\n";
  test::write_file(planes, std::string(kBad, sizeof kBad - 1));
  const auto result = run_stfx("render " + kClip + " --planes " + planes + " -o " + dir.file("o.png"));
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_EQ(std::count(result.output.begin(), result.output.end(), '\n'), 1) << result.output;
  EXPECT_EQ(result.output.find('\x1b'), std::string::npos) << "an escape sequence reached the terminal";
  EXPECT_EQ(result.output.find('\0'), std::string::npos);
  EXPECT_THAT(result.output, HasSubstr("\\x1b"));
  EXPECT_THAT(result.output, HasSubstr(planes + ":3:"));
}

// A misspelt command is named, with the nearest one.
TEST(HostileCli, UnknownCommandsSuggestTheNearest) {
  const auto result = run_stfx("rendr x -o y");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.output, HasSubstr("unknown command 'rendr' (did you mean 'render'?)"));
  const auto far = run_stfx("frobnicate");
  EXPECT_EQ(far.exit_code, 2);
  EXPECT_THAT(far.output, HasSubstr("unknown command 'frobnicate'"));
  EXPECT_THAT(far.output, HasSubstr("commands: info, render"));
}

// FIFOs and symlink loops get their own words, never a wait or "no such file".
TEST(HostileCli, FifosAndSymlinkLoopsAreRefusedAtOnce) {
  ScratchDir dir;
  const std::string fifo = dir.file("in.mp4");
  ASSERT_EQ(run_command("mkfifo " + fifo).exit_code, 0);
  const auto video = run_command("timeout 20 " + std::string(STFX_CLI) + " info " + fifo);
  EXPECT_EQ(video.exit_code, 2) << video.output;
  EXPECT_THAT(video.output, HasSubstr("not a regular file"));
  const std::string config = dir.file("piece.toml");
  ASSERT_EQ(run_command("mkfifo " + config).exit_code, 0);
  const auto checked = run_command("timeout 20 " + std::string(STFX_CLI) + " config check " + config);
  EXPECT_EQ(checked.exit_code, 2) << checked.output;
  EXPECT_THAT(checked.output, HasSubstr("not a regular file"));
  const std::string plane_fifo = dir.file("p.plane");
  ASSERT_EQ(run_command("mkfifo " + plane_fifo).exit_code, 0);
  const auto plane = run_command("timeout 20 " + std::string(STFX_CLI) + " planes " + plane_fifo);
  EXPECT_EQ(plane.exit_code, 2) << plane.output;
  const std::string loop = dir.file("loop.mp4");
  fs::create_symlink(loop, loop);
  const auto looped = run_stfx("info " + loop);
  EXPECT_EQ(looped.exit_code, 2);
  EXPECT_THAT(looped.output, HasSubstr("symbolic links"));
}

}  // namespace
}  // namespace stfx

namespace stfx {
namespace {

// run counts output frames (--count N; --frames N still works), render and
// view take a range of input frames: a range given to run says so.
TEST(HostileCli, RunTakesACountNotARange) {
  const std::string piece = test::source_path("config/liquid-time.toml");
  const auto count = run_stfx("run " + piece + " --virtual-clock --count 3 --hash -q");
  ASSERT_EQ(count.exit_code, 0) << count.output;
  const auto old_name = run_stfx("run " + piece + " --virtual-clock --frames 3 --hash -q");
  ASSERT_EQ(old_name.exit_code, 0) << old_name.output;
  EXPECT_EQ(count.output, old_name.output);
  EXPECT_EQ(std::count(count.output.begin(), count.output.end(), '\n'), 3) << count.output;
  const auto range = run_stfx("run " + piece + " --virtual-clock --frames 10:20");
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_THAT(range.output, HasSubstr("--count N"));
  const auto zero = run_stfx("run " + piece + " --count 0");
  EXPECT_EQ(zero.exit_code, 2);
  EXPECT_THAT(zero.output, ::testing::Not(HasSubstr("1.79769e+308")));
}

// A corrupt video: one line naming the file, FFmpeg's own words quoted in it,
// none of FFmpeg's log lines on stderr.
TEST(HostileCli, ACorruptVideoIsOneLineNamingTheFile) {
  ScratchDir dir;
  // The index (moov) damaged: FFmpeg's demuxer complains, stfx says one line.
  std::string bytes = test::read_file(kClip);
  const std::size_t moov = bytes.find("moov");
  ASSERT_NE(moov, std::string::npos);
  for (std::size_t at = moov + 200; at < std::min(bytes.size(), moov + 4000); at += 7) {
    bytes[at] = static_cast<char>(bytes[at] ^ 0x5a);
  }
  const std::string corrupt = dir.file("corrupt.mp4");
  test::write_file(corrupt, bytes);
  const auto result = run_stfx("render " + corrupt + " " + kPlane + " -o " + dir.file("o.png"));
  EXPECT_EQ(result.exit_code, 2) << result.output;
  for (std::size_t start = 0; start < result.output.size();) {
    const std::size_t end = result.output.find('\n', start);
    const std::string line = result.output.substr(start, end - start);
    EXPECT_EQ(line.rfind("stfx: ", 0), 0U) << "a line not from stfx: " << line;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  EXPECT_THAT(result.output, HasSubstr(corrupt));
  EXPECT_FALSE(fs::exists(dir.file("o.png")));
}

// view's two outputs appear together: when the front plane's image cannot be
// written (a 64 KiB file limit: the small view fits, the 768x432 front does
// not), the view is not left behind either.
TEST(HostileCli, ViewsTwoOutputsAppearTogether) {
  ScratchDir dir;
  ScratchDir scripts;
  test::write_file(scripts.file("view.sh"), "trap '' XFSZ; ulimit -f 64; " + std::string(STFX_CLI) + " view " + kClip +
                                                " --frames 0:20 --size 80x60 --renderer software --planes " +
                                                test::source_path("config/effects/thesis-example.plane") + " -o " +
                                                dir.file("view.png") + " --front-plane-image " + dir.file("front.png") +
                                                "\n");
  const auto result = run_command("bash " + scripts.file("view.sh"));
  EXPECT_EQ(result.exit_code, 3) << result.output;
  EXPECT_THAT(result.output, HasSubstr("front.png"));
  EXPECT_TRUE(dir.entries().empty()) << "left: " << dir.entries().size() << " files";
}

}  // namespace
}  // namespace stfx
