// The software renderer: the STV in main memory (the rolling buffer's ring,
// live/live_volume.h, with its one age table) sampled by the CPU resampler,
// the shared delay loop (live/delay_sampler.h) and the ray caster. Every
// effect and app reaches it through the Renderer interface; the class is
// public so tests can read the frames it holds.
#pragma once

#include <memory>

#include "live/live_volume.h"
#include "render/renderer.h"
#include "software/ray_caster.h"

namespace stfx {

class SoftwareRenderer final : public Renderer {
 public:
  [[nodiscard]] const char* name() const override { return "software"; }
  Result<void> allocate(const PlaneLayout& layout, int capacity) override;
  // The strips the resampler reads fastest (fastest_voxel_order()).
  [[nodiscard]] VoxelOrder preferred_order(Interpolation interpolation, int channels,
                                           std::span<const Plane> planes) const override;
  // Keeps the loaded volume's memory: no copy.
  Result<void> adopt(Volume&& volume) override;
  Result<void> push(const std::uint8_t* pixels) override;
  [[nodiscard]] int depth() const override { return frames_.size(); }
  [[nodiscard]] int capacity() const override { return frames_.capacity(); }
  Result<void> copy_newest(Image& out) override;
  // Samples the whole ring (depth = capacity, ages past the frames held
  // clamped to the oldest, as the live effects expect).
  Result<void> resample(const Plane& plane, const SampleSettings& settings, Image& out) override;
  Result<void> resample_points(const SurfaceGrid& points, const SampleSettings& settings, Image& out) override;
  Result<void> sample_delays(const DelayRequest& request, Image& out) override;
  Result<void> render_view(const ViewSettings& settings, Image& out) override;

  // The frames held (empty before allocate()).
  [[nodiscard]] const LiveVolume& frames() const { return frames_; }

 private:
  LiveVolume frames_;
  VolumeView held_;
  std::unique_ptr<SoftwareVolumeViewer> viewer_;
};

std::unique_ptr<Renderer> make_software_renderer();

}  // namespace stfx
