// Where `stfx run` and `stfx preview` show their frames: nowhere (offscreen,
// files are the sinks' business) or an SDL2 window (window_presenter.h).
//
// A presenter is driven from one thread: present() then poll_events() once per
// frame. Errors are one-line Results; nothing throws across this boundary.
// Input comes as one ordered list of events (keys and the mouse), so a drag
// and the keys around it are seen in the order they happened.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/result.h"
#include "stv/frame.h"

namespace stfx {

// Keys a presenter reports: printable ASCII as itself, the rest as these
// codes (above the ASCII range so both fit one int).
enum PresenterKey : int {
  kKeyEscape = 27,
  kKeyLeft = 0x100,
  kKeyRight,
  kKeyUp,
  kKeyDown,
  kKeyTab = 9,
};

// Mouse buttons as SDL numbers them.
enum PointerButton : int { kButtonLeft = 1, kButtonMiddle = 2, kButtonRight = 3 };

// One input event. Pointer positions are in the presented frame's pixels
// (pixel i spans [i, i + 1)), whatever the window's size: outside the frame
// (the letterbox bars) they are below 0 or past its size.
struct InputEvent {
  enum class Kind { Key, Press, Move, Release };
  Kind kind = Kind::Key;
  int key = 0;     // Key: a PresenterKey or printable ASCII
  int button = 0;  // Press, Release: a PointerButton
  double x = 0;    // Press, Move, Release
  double y = 0;
  bool shift = false;  // Shift was held
};

struct PresenterOptions {
  std::string title = "stfx";
  bool fullscreen = false;   // fullscreen-desktop: no mode switch on the gallery's display
  bool hide_cursor = false;  // a visitor should not see a mouse pointer
  // Window size before the first frame; 0: the first frame's size.
  int width = 0;
  int height = 0;
  // Esc, q and closing the window ask to quit; false frees q for a caller's
  // own key binding (Esc still quits).
  bool q_quits = true;
};

class Presenter {
 public:
  virtual ~Presenter() = default;
  // Shows one frame (borrowed for the call).
  virtual Result<void> present(const Frame& frame) = 0;
  // Handles pending window events; true once a quit was asked for (and from
  // then on). Key presses other than the quitting ones and mouse button and
  // motion events are appended to `events`, in order, when it is given.
  virtual bool poll_events(std::vector<InputEvent>* events) = 0;
  [[nodiscard]] virtual const char* name() const = 0;
};

// A presenter that shows nothing and never asks to quit.
std::unique_ptr<Presenter> make_offscreen_presenter();

// "offscreen" or "window"; anything else is a BadInput error.
Result<std::unique_ptr<Presenter>> open_presenter(const std::string& kind, const PresenterOptions& options);

}  // namespace stfx
