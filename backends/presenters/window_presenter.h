// The SDL2 window presenter: one window, an accelerated (or software)
// SDL_Renderer and one streaming texture sized to the frames, letterboxed
// into the window. Esc, q (unless turned off) or closing the window ask to
// quit.
//
// Without a display SDL_Init fails and so does opening: "window: no display
// (SDL: ...)". SDL's own SIGINT/SIGTERM handlers are turned off, the app's
// stay in charge.
#pragma once

#include <memory>

#include "presenters/presenter.h"

namespace stfx {

Result<std::unique_ptr<Presenter>> make_window_presenter(const PresenterOptions& options);

}  // namespace stfx
