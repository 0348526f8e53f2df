#include "render/renderer.h"

#include <string>

namespace stfx {

Result<void> Renderer::sample_delays(const DelayRequest& /*request*/, Image& /*out*/) {
  return bad_input(std::string("renderer ") + name() + " does not sample time maps yet (use --renderer software)");
}

Result<void> Renderer::render_view(const ViewSettings& /*settings*/, Image& /*out*/) {
  return bad_input(std::string("renderer ") + name() + " does not render volume views (use --renderer software)");
}

}  // namespace stfx
