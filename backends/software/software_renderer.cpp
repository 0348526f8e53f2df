#include "software/software_renderer.h"

#include <cstring>

#include "core/memory_budget.h"
#include "live/delay_sampler.h"
#include "sampling/surface_resampler.h"

namespace stfx {

Result<void> SoftwareRenderer::allocate(const PlaneLayout& layout, int capacity) {
  if (capacity < 1) return bad_input("software renderer: capacity must be at least 1");
  MemoryBudget budget = MemoryBudget::from_physical_ram();
  viewer_.reset();
  frames_ = LiveVolume{};  // the old ring's memory goes back before the new one is claimed
  auto ring = LiveVolume::create(layout, capacity, budget);
  if (!ring) return ring.error();
  frames_ = std::move(ring.value());
  return {};
}

VoxelOrder SoftwareRenderer::preferred_order(Interpolation interpolation, int channels,
                                             std::span<const Plane> planes) const {
  return fastest_voxel_order(interpolation, channels, planes);
}

Result<void> SoftwareRenderer::adopt(Volume&& volume) {
  if (volume.size() == 0) return bad_input("software renderer: the volume has no frames");
  viewer_.reset();
  frames_ = LiveVolume::adopt(std::move(volume));
  return {};
}

Result<void> SoftwareRenderer::push(const std::uint8_t* pixels) {
  if (frames_.capacity() == 0) return internal_error("software renderer: push before allocate");
  frames_.push(pixels);
  viewer_.reset();  // the brick map describes the volume before this frame
  return {};
}

Result<void> SoftwareRenderer::copy_newest(Image& out) {
  if (frames_.empty()) return internal_error("software renderer: copy_newest before the first push");
  if (out.pixels.size() != frames_.layout().bytes()) {
    return internal_error("software renderer: the output's layout differs from the volume's");
  }
  std::memcpy(out.pixels.data(), frames_.frame_by_age(0), out.pixels.size());
  return {};
}

Result<void> SoftwareRenderer::resample(const Plane& plane, const SampleSettings& settings, Image& out) {
  if (frames_.empty()) return internal_error("software renderer: resample before the first push");
  if (out.layout.channels != frames_.layout().channels) {
    return internal_error("software renderer: output channels differ from the volume's");
  }
  stfx::resample(frames_.view(), plane, out, settings);
  return {};
}

Result<void> SoftwareRenderer::resample_points(const SurfaceGrid& points, const SampleSettings& settings, Image& out) {
  if (frames_.empty()) return internal_error("software renderer: resample_points before the first push");
  return stfx::resample_points(frames_.view(), points, out, settings);
}

Result<void> SoftwareRenderer::sample_delays(const DelayRequest& request, Image& out) {
  if (frames_.layout().channels != 3 || out.layout.channels != 3) {
    return bad_input("software renderer: time maps sample RGB volumes");
  }
  if (frames_.order() != VoxelOrder::Rows) {
    return internal_error("software renderer: time maps sample a buffer stored in rows");
  }
  if (frames_.empty()) return internal_error("software renderer: sample_delays before the first push");
  sample_mapped_frame({frames_.ages(), frames_.capacity() - 1, out.layout.width, out.layout.height, request.shutter},
                      request.map, request.scale, request.offset, request.threads, out.pixels.data());
  return {};
}

Result<void> SoftwareRenderer::render_view(const ViewSettings& settings, Image& out) {
  if (frames_.empty()) return bad_input("software renderer: a volume view needs at least one frame");
  if (frames_.order() != VoxelOrder::Rows) {
    return internal_error("software renderer: volume views read a volume stored in rows");
  }
  // Built on the first view after a push (its brick map reads every voxel
  // once) and kept for further views of the same frames.
  if (!viewer_) {
    held_ = frames_.held_view();
    viewer_ = std::make_unique<SoftwareVolumeViewer>(held_, settings.threads);
  }
  return viewer_->render(settings, out);
}

std::unique_ptr<Renderer> make_software_renderer() {
  return std::make_unique<SoftwareRenderer>();
}

}  // namespace stfx
