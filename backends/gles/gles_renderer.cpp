// Placeholder until the GLES backend lands: reports itself unavailable.
#include "gles/gles_renderer.h"

namespace stfx {

Result<std::unique_ptr<Renderer>> open_gles_renderer() {
  return internal_error("not built yet");
}

}  // namespace stfx
