// The SDL2 window presenter: one window, an accelerated (or software)
// SDL_Renderer and one streaming texture sized to the frames, letterboxed
// into the window. Esc, q (unless turned off) or closing the window ask to
// quit.
//
// Without a display SDL_Init fails and so does opening: "window: no display
// (SDL: ...)". SDL's own SIGINT/SIGTERM handlers are turned off, the app's
// stay in charge.
//
// It shares its thread with the GLES backend: SDL renders through EGL on
// every platform (on X11 too: libglvnd refuses an EGL context beside a GLX
// one on a thread), and present() lets go of the current context first, so
// that SDL makes its own current again; the backend makes its own current
// before each of its calls.
#pragma once

#include <memory>

#include "presenters/presenter.h"

namespace stfx {

Result<std::unique_ptr<Presenter>> make_window_presenter(const PresenterOptions& options);

}  // namespace stfx
