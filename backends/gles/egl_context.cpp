#include "gles/egl_context.h"

// Keep Xlib out (see the header); the headless paths never need it.
#define EGL_NO_X11 1
#define MESA_EGL_NO_X11_HEADERS 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>

#include <cstring>

#include "gles/gl_util.h"

namespace stfx::gles {

struct EglContext::Handles {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLSurface surface = EGL_NO_SURFACE;  // stays EGL_NO_SURFACE when surfaceless
  EGLContext context = EGL_NO_CONTEXT;
};

namespace {

std::string egl_error_name(EGLint code) {
  switch (code) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE:
      return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP:
      return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
      return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
      return "EGL_CONTEXT_LOST";
    default:
      return "EGL error " + std::to_string(code);
  }
}

std::string last_egl_error() {
  return egl_error_name(eglGetError());
}

// An initialised display, `surfaceless` telling which path gave it.
Result<EGLDisplay> open_display(bool& surfaceless, std::string& tried) {
  const char* client_extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (has_extension(client_extensions, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay display = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display != EGL_NO_DISPLAY && eglInitialize(display, nullptr, nullptr) == EGL_TRUE) {
      surfaceless = true;
      return display;
    }
    tried = "surfaceless: " + last_egl_error() + "; ";
  } else {
    tried = "no EGL_MESA_platform_surfaceless; ";
  }
  EGLDisplay display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
  if (display == EGL_NO_DISPLAY) return internal_error("no EGL display (" + tried + "default: none)");
  if (eglInitialize(display, nullptr, nullptr) != EGL_TRUE) {
    return internal_error("no EGL display (" + tried + "default: " + last_egl_error() + ")");
  }
  surfaceless = false;
  return display;
}

Result<EGLConfig> choose_config(EGLDisplay display, bool surfaceless) {
  // The context only renders into framebuffer objects; the pbuffer (when
  // there is one) is never drawn to, so any colour format will do.
  const EGLint attributes[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_SURFACE_TYPE,
                               surfaceless ? EGL_DONT_CARE : EGL_PBUFFER_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (eglChooseConfig(display, attributes, &config, 1, &count) != EGL_TRUE) {
    return internal_error("no GLES 3 context: eglChooseConfig: " + last_egl_error());
  }
  if (count < 1) return internal_error("no GLES 3 context: no EGL config renders OpenGL ES 3");
  return config;
}

}  // namespace

Result<std::unique_ptr<EglContext>> EglContext::open() {
  auto handles = std::make_unique<Handles>();
  bool surfaceless = false;
  std::string tried;
  auto display = open_display(surfaceless, tried);
  if (!display) return display.error();
  handles->display = display.value();
  // Not eglTerminate()d on failure or in the destructor: EGL displays are
  // process-wide, and terminating one would pull it from under every other
  // renderer (or library) using the same display.
  if (eglBindAPI(EGL_OPENGL_ES_API) != EGL_TRUE)
    return internal_error("no GLES 3 context: eglBindAPI: " + last_egl_error());
  if (surfaceless && !has_extension(eglQueryString(handles->display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context")) {
    return internal_error("no GLES 3 context: the surfaceless display lacks EGL_KHR_surfaceless_context");
  }
  auto config = choose_config(handles->display, surfaceless);
  if (!config) return config.error();

  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0, EGL_NONE};
  handles->context = eglCreateContext(handles->display, config.value(), EGL_NO_CONTEXT, context_attributes);
  if (handles->context == EGL_NO_CONTEXT) return internal_error("no GLES 3 context: " + last_egl_error());
  auto context = std::unique_ptr<EglContext>(new EglContext(std::move(handles)));  // private constructor

  Handles& h = *context->handles_;
  if (!surfaceless) {
    const EGLint pbuffer_attributes[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
    h.surface = eglCreatePbufferSurface(h.display, config.value(), pbuffer_attributes);
    if (h.surface == EGL_NO_SURFACE) return internal_error("no GLES 3 context: 1x1 pbuffer: " + last_egl_error());
  }
  STFX_TRY(context->make_current());

  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));    // NOLINT: GL returns GLubyte*
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));  // NOLINT
  if (version == nullptr || std::strncmp(version, "OpenGL ES 3", 11) != 0) {
    return internal_error(std::string("no GLES 3 context: the driver gave ") + (version ? version : "no GL_VERSION"));
  }
  context->description_ = std::string(surfaceless ? "surfaceless" : "pbuffer") + ": " + version + " (" +
                          (renderer ? renderer : "unknown renderer") + ")";
  return context;
}

EglContext::EglContext(std::unique_ptr<Handles> handles) : handles_(std::move(handles)) {}

EglContext::~EglContext() {
  if (eglGetCurrentContext() == handles_->context) {
    eglMakeCurrent(handles_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  if (handles_->surface != EGL_NO_SURFACE) eglDestroySurface(handles_->display, handles_->surface);
  if (handles_->context != EGL_NO_CONTEXT) eglDestroyContext(handles_->display, handles_->context);
}

Result<void> EglContext::make_current() {
  if (eglGetCurrentContext() == handles_->context) return {};
  if (eglMakeCurrent(handles_->display, handles_->surface, handles_->surface, handles_->context) != EGL_TRUE) {
    return internal_error("gles renderer: eglMakeCurrent: " + last_egl_error());
  }
  return {};
}

}  // namespace stfx::gles
