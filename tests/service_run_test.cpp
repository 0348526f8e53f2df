// `stfx run` stopping and writing like a service should:
//  - SIGTERM on the real clock ends the run within 2 s with exit 0 and the
//    output complete (readable to its last frame), also while the loop waits
//    for a slow source's next frame;
//  - the stop guard (service/stop_guard.h) fires when a run does not end in
//    time after the stop flag (a source blocked in next()), and never when it
//    does;
//  - nothing is written outside the configured outputs (-o and
//    output.status_file): the working folder, $HOME and $TMPDIR stay empty,
//    and, where strace can watch, no file outside the output folder is opened
//    for writing, created, renamed or removed (a read-only root stays
//    untouched).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "io/format.h"
#include "service_support.h"
#include "stop_guard.h"
#include "test_support.h"

namespace stfx {
namespace {

namespace fs = std::filesystem;

std::string piece(const std::string& spec, const std::string& extra = "") {
  return "[source]\nspec = \"" + spec +
         "\"\n[buffer]\nframes = 12\n[[scene]]\nname = \"ramp\"\neffect = \"time-map\"\nduration = 60\n"
         "[scene.time_map]\ngenerator = \"horizontal\"\n" +
         extra;
}

std::size_t frames_in(const std::string& path) {
  auto reader = open_reader(path, {});
  EXPECT_TRUE(reader) << reader.error().message;
  if (!reader) return 0;
  Frame frame;
  frame.allocate(reader.value()->info().format);
  std::size_t count = 0;
  while (true) {
    auto more = reader.value()->read(frame);
    EXPECT_TRUE(more) << more.error().message;
    if (!more || !*more) break;
    ++count;
  }
  return count;
}

TEST(ServiceStop, SigtermEndsARealTimeRunWithinTwoSecondsAndTheOutputIsComplete) {
  test::ScratchDir dir;
  const std::string config = dir.file("piece.toml");
  test::write_file(config, piece("virtual:shapes?size=64x48&fps=30"));
  const std::string out = dir.file("out.mp4");
  test::Child child({STFX_CLI, "run", config, "-o", out}, {});
  // Running on the real clock: wait for the first status line (a second in).
  ASSERT_TRUE(child.wait_for_output(" fps | dropped", 10.0)) << child.output();
  const auto term = test::Steady::now();
  child.signal(SIGTERM);
  const int code = child.wait_exit(2.0);
  const double took = test::seconds_since(term);
  ASSERT_EQ(code, 0) << child.output();
  EXPECT_LT(took, 2.0);
  EXPECT_NE(child.output().find(" written to "), std::string::npos) << child.output();
  // Complete: every frame decodes, the container is finished, no temporary left.
  const std::size_t frames = frames_in(out);
  EXPECT_GE(frames, 25U);
  for (const std::string& name : dir.entries()) EXPECT_TRUE(name == "piece.toml" || name == "out.mp4") << name;
  // The count the run reported is what the file holds.
  EXPECT_NE(child.output().find(std::to_string(frames) + " out"), std::string::npos) << child.output();
}

TEST(ServiceStop, SigtermIsPromptWhileWaitingForASlowSource) {
  test::ScratchDir dir;
  const std::string config = dir.file("piece.toml");
  test::write_file(config, piece("virtual:shapes?size=64x48&fps=0.2"));  // a frame every 5 s
  const std::string out = dir.file("out.mp4");
  test::Child child({STFX_CLI, "run", config, "-o", out}, {});
  ASSERT_TRUE(child.wait_for_output("running ", 10.0)) << child.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // the first frame shown, waiting for the second
  const auto term = test::Steady::now();
  child.signal(SIGTERM);
  EXPECT_EQ(child.wait_exit(2.0), 0) << child.output();
  EXPECT_LT(test::seconds_since(term), 2.0);
  EXPECT_EQ(frames_in(out), 1U);
}

TEST(ServiceStop, SigintStopsLikeSigterm) {
  test::ScratchDir dir;
  const std::string config = dir.file("piece.toml");
  test::write_file(config, piece("virtual:shapes?size=64x48&fps=30"));
  test::Child child({STFX_CLI, "run", config}, {});
  ASSERT_TRUE(child.wait_for_output("running ", 10.0)) << child.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  child.signal(SIGINT);
  EXPECT_EQ(child.wait_exit(2.0), 0) << child.output();
}

TEST(ServiceStop, TheGuardFiresOnlyWhenTheRunOverstaysTheGrace) {
  std::atomic<bool> stop{false};
  std::atomic<int> fired{0};
  {
    StopGuard guard(stop, std::chrono::milliseconds(200), [&fired] { fired.fetch_add(1); });
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    EXPECT_EQ(fired.load(), 0) << "not armed before the stop";
    const auto asked = test::Steady::now();
    stop.store(true);
    while (fired.load() == 0 && test::seconds_since(asked) < 2.0)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_EQ(fired.load(), 1);
    EXPECT_GE(test::seconds_since(asked), 0.19);
    EXPECT_LT(test::seconds_since(asked), 0.5);
  }
  stop.store(false);
  fired.store(0);
  {
    StopGuard guard(stop, std::chrono::milliseconds(200), [&fired] { fired.fetch_add(1); });
    stop.store(true);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    guard.finished();  // the run ended in time
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  EXPECT_EQ(fired.load(), 0);
  stop.store(false);
  {
    StopGuard guard(stop, std::chrono::milliseconds(50), [&fired] { fired.fetch_add(1); });
  }  // never stopped: the destructor ends the watch
  EXPECT_EQ(fired.load(), 0);
}

// ---- writes only to the configured outputs ----------------------------------------

class ServiceWrites : public testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(cwd_.path());
    outputs_ = dir_.file("outputs");
    fs::create_directories(outputs_);
    config_ = dir_.file("piece.toml");
    test::write_file(config_, piece("virtual:walker?size=64x48&fps=30",
                                    "[output]\nstatus_file = \"outputs/status.txt\"\n"
                                    "[status]\nlisten = \"127.0.0.1:0\"\n"));
  }
  std::vector<std::string> args() const {
    return {"run", config_, "--virtual-clock", "--frames", "90", "-o", outputs_ + "/out.mp4"};
  }
  std::vector<std::string> env() const { return {"HOME=" + home_.path().string(), "TMPDIR=" + tmp_.path().string()}; }
  test::ScratchDir dir_;
  test::ScratchDir cwd_;
  test::ScratchDir home_;
  test::ScratchDir tmp_;
  std::string outputs_;
  std::string config_;
};

TEST_F(ServiceWrites, NothingLandsInTheWorkingFolderHomeOrTmp) {
  std::vector<std::string> argv = {STFX_CLI};
  for (const std::string& a : args()) argv.push_back(a);
  test::Child child(argv, env(), cwd_.path().string());
  ASSERT_EQ(child.wait_exit(60.0), 0) << child.output();
  EXPECT_TRUE(cwd_.entries().empty());
  EXPECT_TRUE(home_.entries().empty());
  EXPECT_TRUE(tmp_.entries().empty());
  std::vector<std::string> outputs;
  for (const auto& e : fs::directory_iterator(outputs_)) outputs.push_back(e.path().filename().string());
  std::sort(outputs.begin(), outputs.end());
  // The status file is written once a wall second: there if the run took that long.
  if (outputs.size() == 2) {
    EXPECT_EQ(outputs[1], "status.txt");
  }
  ASSERT_FALSE(outputs.empty());
  EXPECT_EQ(outputs[0], "out.mp4");
  EXPECT_LE(outputs.size(), 2U);
}

// Every path the run opened for writing, created, renamed, linked or removed.
std::vector<std::string> written_paths(const std::string& trace) {
  std::vector<std::string> paths;
  std::istringstream in(trace);
  std::string line;
  const std::regex quoted("\"([^\"]*)\"");
  while (std::getline(in, line)) {
    const bool open = line.find("open") != std::string::npos &&
                      (line.find("O_WRONLY") != std::string::npos || line.find("O_RDWR") != std::string::npos ||
                       line.find("O_CREAT") != std::string::npos || line.find("O_TRUNC") != std::string::npos);
    static const std::regex changing(
        R"(\b(creat|mkdir\w*|mknod\w*|rename\w*|unlink\w*|rmdir|link\w*|symlink\w*|truncate\w*|f?chmod\w*|f?chown\w*|lchown|utime\w*|futimesat|l?setxattr|l?removexattr)\()");
    const bool changes = std::regex_search(line, changing);
    if (!open && !changes) continue;
    if (line.find("= -1") != std::string::npos && !changes) continue;  // a failed open changed nothing
    for (std::sregex_iterator it(line.begin(), line.end(), quoted), end; it != end; ++it) paths.push_back((*it)[1]);
  }
  return paths;
}

class ServiceWritesTraced : public ServiceWrites {
 protected:
  // Runs the piece under strace; every path written, or a skip reason.
  std::vector<std::string> traced(const std::string& extra_args, const std::string& extra_env, std::string& skip) {
    const auto probe = test::run_command("strace -f -o /dev/null true");
    if (probe.exit_code != 0) {
      skip = "strace cannot trace here: " + probe.output;
      return {};
    }
    const std::string trace = dir_.file("trace.txt");
    // LeakSanitizer cannot run under ptrace (sanitizer builds): this run's
    // leaks are the untraced tests' to find.
    std::string command = "cd " + cwd_.path().string() + " && env HOME=" + home_.path().string() +
                          " TMPDIR=" + tmp_.path().string() + " ASAN_OPTIONS=\"${ASAN_OPTIONS:-}:detect_leaks=0\" " +
                          extra_env + " strace -f -qq -o " + trace + " -e trace=%file " STFX_CLI;
    for (const std::string& a : args()) command += " '" + a + "'";
    command += " " + extra_args;
    const auto run = test::run_command(command);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return written_paths(test::read_file(trace));
  }
  void expect_only_outputs(const std::vector<std::string>& paths) const {
    EXPECT_FALSE(paths.empty()) << "the output itself is written";
    for (const std::string& path : paths) {
      const bool output = path.rfind(outputs_ + "/", 0) == 0;
      const bool device = path == "/dev/null" || path.rfind("/dev/dri/", 0) == 0 || path.rfind("/dev/shm/", 0) == 0;
      EXPECT_TRUE(output || device) << "written outside the outputs: " << path;
    }
  }
};

TEST_F(ServiceWritesTraced, StraceSeesNoWriteOutsideTheOutputs) {
  std::string skip;
  const std::vector<std::string> paths = traced("", "", skip);
  if (!skip.empty()) GTEST_SKIP() << skip;
  expect_only_outputs(paths);
}

// The GLES renderer too, with the unit's environment: Mesa would otherwise
// keep a shader cache in the user's home (~/.cache/mesa_shader_cache).
TEST_F(ServiceWritesTraced, TheGlesRendererWithTheUnitsEnvironmentWritesNothingElseEither) {
  // Only a working GLES (llvmpipe headless counts) says anything here.
  const auto probe = test::run_command("MESA_SHADER_CACHE_DISABLE=true " STFX_CLI " run '" + config_ +
                                       "' --virtual-clock --frames 1 --renderer gles -q");
  if (probe.exit_code != 0) GTEST_SKIP() << "no GLES here: " << probe.output;
  std::string skip;
  const std::vector<std::string> paths = traced("--renderer gles", "MESA_SHADER_CACHE_DISABLE=true", skip);
  if (!skip.empty()) GTEST_SKIP() << skip;
  expect_only_outputs(paths);
}

}  // namespace
}  // namespace stfx
