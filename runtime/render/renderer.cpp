#include "render/renderer.h"

#include <string>
#include <vector>

namespace stfx {

Result<void> Renderer::sample_delays(const DelayRequest& /*request*/, Image& /*out*/) {
  return bad_input(std::string("renderer ") + name() + " does not sample time maps yet (use --renderer software)");
}

Result<void> Renderer::resample_points(const SurfaceGrid& /*points*/, const SampleSettings& /*settings*/,
                                       Image& /*out*/) {
  return bad_input(std::string("renderer ") + name() + " does not sample surfaces yet (use --renderer software)");
}

Result<void> Renderer::render_view(const ViewSettings& /*settings*/, Image& /*out*/) {
  return bad_input(std::string("renderer ") + name() + " does not render volume views (use --renderer software)");
}

VoxelOrder Renderer::preferred_order(Interpolation /*interpolation*/, int /*channels*/,
                                     std::span<const Plane> /*planes*/) const {
  return VoxelOrder::Rows;
}

Result<void> Renderer::adopt(Volume&& volume) {
  const Volume taken = std::move(volume);  // freed on return, whatever happens
  STFX_TRY(allocate(taken.layout(), static_cast<int>(taken.size())));
  std::vector<std::uint8_t> rows(taken.order() == VoxelOrder::Rows ? 0 : taken.layout().bytes());
  for (std::size_t t = 0; t < taken.size(); ++t) {
    if (rows.empty()) {
      STFX_TRY(push(taken.frame_at(t)));
    } else {
      (void)taken.copy_rows_at(t, rows.data());
      STFX_TRY(push(rows.data()));
    }
  }
  return {};
}

Result<void> Renderer::copy_newest(Image& out) {
  if (depth() == 0) return internal_error(std::string("renderer ") + name() + ": copy_newest before the first push");
  const auto newest = static_cast<double>(capacity() - 1);
  SampleSettings settings;
  settings.interpolation = Interpolation::Nearest;
  return resample(plane_from_axes({-0.5, -0.5, newest}, {1, 0, 0}, {0, 1, 0}), settings, out);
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
