// The window tests' shared pieces (window_presenter_test, preview_seeds_test):
// an Xvfb per test, waiting for the display and for stfx's window,
// screenshots that wait for the window to settle, and p-then-Escape.
// Included by each of those test binaries (one translation unit each).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <string>

#include "frame_helpers.h"
#include "io/format.h"
#include "stv/frame.h"
#include "test_support.h"

namespace stfx::xvfb {

inline Frame read_png(const std::string& path) {
  auto reader = open_reader(path, {});
  EXPECT_TRUE(reader) << path << ": " << (reader ? "" : reader.error().message);
  if (!reader) return {};
  auto frames = test::read_all(**reader);
  return frames.empty() ? Frame{} : std::move(frames.front());
}

inline const char* const kShapes = "'virtual:shapes?size=320x180&fps=30'";

inline bool have(const std::string& program) {
  return test::run_command("command -v " + program + " >/dev/null").exit_code == 0;
}

// xvfb-run with its own server number range per test process: -a alone
// starts every concurrent test at :99 and they race for it.
inline std::string xvfb_run(int slot, const char* screen = "800x600") {
  const int base = 100 + static_cast<int>(::getpid() % 400) * 4 + slot;
  // Under the sanitizers, the display stack (libdbus, Mesa's driver that SDL
  // unloads at exit) leaks at exit: third-party, so the child runs without
  // leak checking; ASan and UBSan still check every access. No effect on
  // normal builds.
  return "ASAN_OPTIONS=detect_leaks=0 xvfb-run -n " + std::to_string(base) + " -a -s '-screen 0 " + screen + "x24' ";
}

// xvfb-run returns once Xvfb has started, but on a loaded machine the server
// may not take the first client yet (SDL then says "x11 not available"): the
// scripts first wait, up to 10 s, until the display answers.
inline constexpr const char* kWaitForDisplay =
    "i=0; until xdotool getdisplaygeometry >/dev/null 2>&1 || [ $i -ge 50 ]; do sleep 0.2; i=$((i + 1)); done\n";

// The id of stfx's window in $id, waited for up to 20 s while $pid runs; exit
// 10 when it never appears.
inline constexpr const char* kFindWindow = R"(id=""
i=0
while [ -z "$id" ] && [ $i -lt 100 ] && kill -0 $pid 2>/dev/null; do
  id=$(xdotool search --name '^stfx$' | head -n 1)
  [ -n "$id" ] || sleep 0.2
  i=$((i + 1))
done
if [ -z "$id" ]; then echo "no window named stfx"; kill $pid; wait $pid; echo "stfx exit $?"; exit 10; fi
)";

// Screenshots (ffmpeg's x11grab) for the scripts: shot OUT [DIFFERENT_FROM]
// waits until two grabs in a row are equal, drawn (a blank screen compresses
// to a few KB) and, when given, not DIFFERENT_FROM: the window has settled
// after the keys or the mouse.
inline std::string screenshot_function(const test::ScratchDir& dir) {
  return R"(shot() {
  j=0
  a=)" + dir.file("a.png") +
         R"(
  b=)" + dir.file("b.png") +
         R"(
  ffmpeg -loglevel error -f x11grab -i "$DISPLAY" -frames:v 1 -y "$a"
  while [ $j -lt 60 ]; do
    sleep 0.25
    ffmpeg -loglevel error -f x11grab -i "$DISPLAY" -frames:v 1 -y "$b"
    size=$(stat -c %s "$b")
    if cmp -s "$a" "$b" && [ "$size" -gt 20000 ] && { [ -z "$2" ] || ! cmp -s "$b" "$2"; }; then
      mv "$b" "$1"; return 0
    fi
    mv "$b" "$a"
    j=$((j + 1))
  done
  echo "the window never settled for $1"; return 1
}
)";
}

// p saves, Escape quits: the preview must be gone within 5 s, its exit
// status echoed.
inline constexpr const char* kSaveAndQuit = R"(xdotool key p Escape
i=0
while kill -0 $pid 2>/dev/null && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
if kill -0 $pid 2>/dev/null; then echo "preview still running 5 s after Escape"; kill $pid; exit 11; fi
wait $pid
echo "stfx exit $?"
)";

}  // namespace stfx::xvfb
