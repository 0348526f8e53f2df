// A headless EGL display + OpenGL ES 3.0 context for the GLES renderer.
//
// Tries Mesa's surfaceless platform first (no window system, no surface at
// all), then the default display with a 1x1 pbuffer (a driver without
// EGL_MESA_platform_surfaceless still needs something to make current).
// EGL types stay inside egl_context.cpp: Mesa's eglplatform.h pulls in Xlib,
// whose macros (None, Bool, Status) would leak into every includer.
#pragma once

#include <memory>
#include <string>

#include "core/result.h"

namespace stfx::gles {

class EglContext {
 public:
  // Fails with the reason: "no EGL display", "no GLES 3 context: EGL_BAD_...".
  static Result<std::unique_ptr<EglContext>> open();

  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;
  ~EglContext();

  // Makes the context current on the calling thread (a no-op when it is):
  // renderers may be driven from a thread other than the one that opened them.
  Result<void> make_current();

  // "surfaceless: OpenGL ES 3.2 Mesa 22.3.6 (llvmpipe ...)".
  [[nodiscard]] const std::string& description() const { return description_; }

 private:
  struct Handles;
  explicit EglContext(std::unique_ptr<Handles> handles);

  std::unique_ptr<Handles> handles_;
  std::string description_;
};

}  // namespace stfx::gles
