#include "render/renderer.h"

#include <string>

namespace stfx {

Result<void> Renderer::sample_delays(const DelayRequest& /*request*/, Image& /*out*/) {
  return bad_input(std::string("renderer ") + name() + " does not sample time maps yet (use --renderer software)");
}

Result<void> Renderer::render_view(const ViewSettings& /*settings*/, Image& /*out*/) {
  return bad_input(std::string("renderer ") + name() + " does not render volume views (use --renderer software)");
}

bool Renderer::accepts_dmabuf(std::string& why) {
  why = std::string("renderer ") + name() + " reads frames from memory (no DMABUF import)";
  return false;
}

Result<void> Renderer::push_dmabuf(const DmabufFrame& /*frame*/) {
  std::string why;
  (void)accepts_dmabuf(why);
  return bad_input(why);
}

}  // namespace stfx
