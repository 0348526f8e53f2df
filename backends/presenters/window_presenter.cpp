#include "presenters/window_presenter.h"

#include <SDL.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace stfx {
namespace {

class OffscreenPresenter final : public Presenter {
 public:
  Result<void> present(const Frame& /*frame*/) override { return {}; }
  bool poll_events(std::vector<InputEvent>* /*events*/) override { return false; }
  [[nodiscard]] const char* name() const override { return "offscreen"; }
};

Error sdl_error(const std::string& what) {
  return internal_error("window: " + what + " (SDL: " + SDL_GetError() + ")");
}

// SDL's texture format for a frame's colour model; grey ones are expanded to
// RGB24 in a staging buffer since SDL has no 8-bit grey texture format.
std::uint32_t texture_format(ColourModel model) {
  switch (model) {
    case ColourModel::Rgba:
      return SDL_PIXELFORMAT_RGBA32;
    case ColourModel::Yuv420:
      return SDL_PIXELFORMAT_IYUV;
    case ColourModel::Grey:
    case ColourModel::GreyAlpha:
    case ColourModel::Rgb:
      break;
  }
  return SDL_PIXELFORMAT_RGB24;
}

int key_code(SDL_Keycode key) {
  switch (key) {
    case SDLK_LEFT:
      return kKeyLeft;
    case SDLK_RIGHT:
      return kKeyRight;
    case SDLK_UP:
      return kKeyUp;
    case SDLK_DOWN:
      return kKeyDown;
    case SDLK_KP_PLUS:
      return '+';
    case SDLK_KP_MINUS:
      return '-';
    case SDLK_TAB:
      return kKeyTab;
    default:
      break;
  }
  // SDL keycodes of printable keys are their (unshifted) ASCII characters.
  if (key >= 32 && key < 127) return static_cast<int>(key);
  return -1;
}

class WindowPresenter final : public Presenter {
 public:
  explicit WindowPresenter(const PresenterOptions& options) : options_(options) {}
  WindowPresenter(const WindowPresenter&) = delete;
  WindowPresenter& operator=(const WindowPresenter&) = delete;

  ~WindowPresenter() override {
    if (texture_ != nullptr) SDL_DestroyTexture(texture_);
    if (renderer_ != nullptr) SDL_DestroyRenderer(renderer_);
    if (window_ != nullptr) SDL_DestroyWindow(window_);
    if (initialised_) SDL_QuitSubSystem(SDL_INIT_VIDEO);
  }

  Result<void> open() {
    // The app handles SIGINT/SIGTERM itself (a clean finish of the run).
    SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
    // SDL falls back to its offscreen and dummy drivers, which "open" a
    // window nobody sees: only drivers with a screen count (SDL_VIDEODRIVER
    // in the environment still wins). Wayland only when there is a
    // compositor, so its library does not complain on stderr otherwise.
    SDL_SetHint(SDL_HINT_VIDEODRIVER, SDL_getenv("WAYLAND_DISPLAY") != nullptr ? "x11,wayland,KMSDRM" : "x11,KMSDRM");
    // EGL on X11 too, not GLX: the GLES backend's context is EGL, and
    // libglvnd refuses to make an EGL context current on a thread with a
    // GLX one (EGL_BAD_ACCESS, or GLX BadAccess the other way round).
    SDL_SetHint(SDL_HINT_VIDEO_X11_FORCE_EGL, "1");
    if (SDL_InitSubSystem(SDL_INIT_VIDEO) != 0) return sdl_error("no display");
    initialised_ = true;
    int width = options_.width > 0 ? options_.width : 640;
    int height = options_.height > 0 ? options_.height : 360;
    fit_to_display(width, height);
    std::uint32_t flags = SDL_WINDOW_RESIZABLE;
    if (options_.fullscreen) flags |= SDL_WINDOW_FULLSCREEN_DESKTOP;
    window_ =
        SDL_CreateWindow(options_.title.c_str(), SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, width, height, flags);
    if (window_ == nullptr) return sdl_error("cannot open a window");
    // Vsync would tie the run loop's pacing to the display; the loop paces itself.
    renderer_ = SDL_CreateRenderer(window_, -1, SDL_RENDERER_ACCELERATED);
    if (renderer_ == nullptr) renderer_ = SDL_CreateRenderer(window_, -1, SDL_RENDERER_SOFTWARE);
    if (renderer_ == nullptr) return sdl_error("cannot create a renderer");
    SDL_RendererInfo info{};
    gl_renderer_ = SDL_GetRendererInfo(renderer_, &info) == 0 && info.name != nullptr &&
                   std::string(info.name).rfind("opengl", 0) == 0;
    if (options_.hide_cursor) SDL_ShowCursor(SDL_DISABLE);
    SDL_SetRenderDrawColor(renderer_, 0, 0, 0, 255);
    SDL_RenderClear(renderer_);
    SDL_RenderPresent(renderer_);
    return {};
  }

  Result<void> present(const Frame& frame) override {
    // The GLES backend may have made its own context current since the
    // last frame, and SDL only tracks what it made current itself: let go
    // of whatever is current, so that SDL's renderer makes its own current
    // again (the backend does the same before each of its calls).
    if (gl_renderer_) SDL_GL_MakeCurrent(window_, nullptr);
    STFX_TRY(fit_texture(frame.format));
    const Image& first = frame.planes[0];
    int update = 0;
    if (frame.format.model == ColourModel::Yuv420) {
      update = SDL_UpdateYUVTexture(texture_, nullptr, first.pixels.data(), pitch(first), frame.planes[1].pixels.data(),
                                    pitch(frame.planes[1]), frame.planes[2].pixels.data(), pitch(frame.planes[2]));
    } else if (frame.format.model == ColourModel::Grey || frame.format.model == ColourModel::GreyAlpha) {
      expand_grey(first);
      update = SDL_UpdateTexture(texture_, nullptr, staging_.data(), first.layout.width * 3);
    } else {
      update = SDL_UpdateTexture(texture_, nullptr, first.pixels.data(), pitch(first));
    }
    if (update != 0) return sdl_error("cannot update the texture");
    SDL_RenderClear(renderer_);
    if (SDL_RenderCopy(renderer_, texture_, nullptr, nullptr) != 0) return sdl_error("cannot draw the frame");
    SDL_RenderPresent(renderer_);
    return {};
  }

  bool poll_events(std::vector<InputEvent>* events) override {
    SDL_Event event;
    while (SDL_PollEvent(&event) != 0) {
      if (event.type == SDL_QUIT) quit_ = true;
      if (event.type == SDL_WINDOWEVENT && event.window.event == SDL_WINDOWEVENT_CLOSE) quit_ = true;
      if (event.type == SDL_KEYDOWN || event.type == SDL_KEYUP) track_shift(event.key);
      if (events != nullptr) pointer_event(event, shift_, *events);
      if (event.type != SDL_KEYDOWN) continue;
      const SDL_Keycode key = event.key.keysym.sym;
      if (key == SDLK_ESCAPE || (options_.q_quits && key == SDLK_q)) {
        quit_ = true;
        continue;
      }
      int code = key_code(key);
      // Shift+= is '+' on most layouts: zoom keys should not need the keypad.
      if (code == '=' && (event.key.keysym.mod & KMOD_SHIFT) != 0) code = '+';
      if (events != nullptr && code >= 0) {
        InputEvent input;
        input.key = code;
        input.shift = (event.key.keysym.mod & KMOD_SHIFT) != 0;
        events->push_back(input);
      }
    }
    return quit_;
  }

  [[nodiscard]] const char* name() const override { return "window"; }

 private:
  // Whether Shift is down at this point of the event queue: SDL_GetModState()
  // tells the state after the whole queue was read, which loses a Shift+drag
  // that ended before the poll.
  void track_shift(const SDL_KeyboardEvent& key) {
    if (key.keysym.sym == SDLK_LSHIFT || key.keysym.sym == SDLK_RSHIFT) {
      shift_ = key.type == SDL_KEYDOWN;
    } else {
      shift_ = (key.keysym.mod & KMOD_SHIFT) != 0;
    }
  }

  // Mouse buttons and motion. SDL's renderer already gives them in the
  // logical size's pixels (the frame's; see fit_texture), letterbox
  // included; the centre of the pixel under the pointer is reported.
  static void pointer_event(const SDL_Event& event, bool shift, std::vector<InputEvent>& events) {
    InputEvent input;
    if (event.type == SDL_MOUSEMOTION) {
      input.kind = InputEvent::Kind::Move;
      input.x = event.motion.x + 0.5;
      input.y = event.motion.y + 0.5;
    } else if (event.type == SDL_MOUSEBUTTONDOWN || event.type == SDL_MOUSEBUTTONUP) {
      input.kind = event.type == SDL_MOUSEBUTTONDOWN ? InputEvent::Kind::Press : InputEvent::Kind::Release;
      input.button = event.button.button;
      input.x = event.button.x + 0.5;
      input.y = event.button.y + 0.5;
    } else {
      return;
    }
    input.shift = shift;
    events.push_back(input);
  }

  static int pitch(const Image& image) { return static_cast<int>(image.layout.row_bytes()); }

  // The texture is made for the first frame and again only when the format
  // changes (a reloaded config with another shape): no allocation per frame.
  Result<void> fit_texture(const FrameFormat& format) {
    if (texture_ != nullptr && format == texture_format_) return {};
    if (texture_ != nullptr) SDL_DestroyTexture(texture_);
    texture_ = SDL_CreateTexture(renderer_, texture_format(format.model), SDL_TEXTUREACCESS_STREAMING, format.width,
                                 format.height);
    if (texture_ == nullptr) return sdl_error("cannot create a texture");
    texture_format_ = format;
    // Letterboxing: SDL scales the logical size into the window, keeping its aspect.
    SDL_RenderSetLogicalSize(renderer_, format.width, format.height);
    if (format.model == ColourModel::Grey || format.model == ColourModel::GreyAlpha) {
      staging_.resize(static_cast<std::size_t>(format.width) * static_cast<std::size_t>(format.height) * 3);
    }
    // A window (not fullscreen, no size asked for) takes the frame's size once,
    // fitted to the display and centred again.
    if (!sized_ && !options_.fullscreen && options_.width <= 0) {
      int width = format.width;
      int height = format.height;
      fit_to_display(width, height);
      SDL_SetWindowSize(window_, width, height);
      SDL_SetWindowPosition(window_, SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED);
    }
    sized_ = true;
    return {};
  }

  // Without a window manager nothing moves a window that does not fit: it is
  // scaled down (keeping its shape) to the display's usable area, so it is
  // never placed partly off screen. The picture is scaled to the window.
  void fit_to_display(int& width, int& height) const {
    SDL_Rect usable{};
    if (options_.fullscreen || SDL_GetDisplayUsableBounds(0, &usable) != 0 || usable.w <= 0 || usable.h <= 0) return;
    if (width <= usable.w && height <= usable.h) return;
    const double shrink = std::min(static_cast<double>(usable.w) / width, static_cast<double>(usable.h) / height);
    width = std::max(1, static_cast<int>(width * shrink));
    height = std::max(1, static_cast<int>(height * shrink));
  }

  void expand_grey(const Image& image) {
    const auto channels = static_cast<std::size_t>(image.layout.channels);
    const std::size_t count =
        static_cast<std::size_t>(image.layout.width) * static_cast<std::size_t>(image.layout.height);
    for (std::size_t i = 0; i < count; ++i) {
      const std::uint8_t v = image.pixels[i * channels];
      staging_[i * 3] = v;
      staging_[i * 3 + 1] = v;
      staging_[i * 3 + 2] = v;
    }
  }

  PresenterOptions options_;
  bool initialised_ = false;
  bool quit_ = false;
  bool sized_ = false;
  bool shift_ = false;
  bool gl_renderer_ = false;  // SDL renders with OpenGL (ES): a context to share the thread with
  SDL_Window* window_ = nullptr;
  SDL_Renderer* renderer_ = nullptr;
  SDL_Texture* texture_ = nullptr;
  FrameFormat texture_format_;
  std::vector<std::uint8_t> staging_;
};

}  // namespace

std::unique_ptr<Presenter> make_offscreen_presenter() {
  return std::make_unique<OffscreenPresenter>();
}

Result<std::unique_ptr<Presenter>> make_window_presenter(const PresenterOptions& options) {
  auto presenter = std::make_unique<WindowPresenter>(options);
  STFX_TRY(presenter->open());
  return std::unique_ptr<Presenter>(std::move(presenter));
}

Result<std::unique_ptr<Presenter>> open_presenter(const std::string& kind, const PresenterOptions& options) {
  if (kind == "offscreen") return make_offscreen_presenter();
  if (kind == "window") return make_window_presenter(options);
  return bad_input("--present " + kind + ": expected offscreen or window");
}

}  // namespace stfx
