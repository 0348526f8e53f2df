#include "software/software_renderer.h"

#include <vector>

#include "core/memory_budget.h"
#include "live/delay_sampler.h"
#include "software/ray_caster.h"
#include "stv/volume.h"

namespace stfx {
namespace {

class SoftwareRenderer final : public Renderer {
 public:
  [[nodiscard]] const char* name() const override { return "software"; }
  [[nodiscard]] bool samples_in_place() const override { return true; }

  Result<void> allocate(const PlaneLayout& layout, int capacity) override {
    if (capacity < 1) return bad_input("software renderer: capacity must be at least 1");
    MemoryBudget budget = MemoryBudget::from_physical_ram();
    auto volume = Volume::create(layout, static_cast<std::size_t>(capacity), budget, "software renderer");
    if (!volume) return volume.error();
    viewer_.reset();
    volume_ = std::move(volume.value());
    ages_.assign(static_cast<std::size_t>(capacity), nullptr);
    return {};
  }

  Result<void> push(const std::uint8_t* pixels) override {
    if (volume_.capacity() == 0) return internal_error("software renderer: push before allocate");
    volume_.push(pixels);
    viewer_.reset();  // the brick map describes the volume before this frame
    const std::size_t held = volume_.size();
    for (std::size_t age = 0; age < ages_.size(); ++age) ages_[age] = volume_.frame_by_age(age < held ? age : held - 1);
    return {};
  }

  [[nodiscard]] int depth() const override { return static_cast<int>(volume_.size()); }

  Result<void> resample(const Plane& plane, const SampleSettings& settings, Image& out) override {
    if (out.layout.channels != volume_.layout().channels) {
      return internal_error("software renderer: output channels differ from the volume's");
    }
    stfx::resample(volume_.view(), plane, out, settings);
    return {};
  }

  Result<void> sample_delays(const DelayRequest& request, Image& out) override {
    if (volume_.layout().channels != 3 || out.layout.channels != 3) {
      return bad_input("software renderer: time maps sample RGB volumes");
    }
    if (volume_.size() == 0) return internal_error("software renderer: sample_delays before the first push");
    sample_mapped_frame(
        {ages_.data(), static_cast<int>(ages_.size()) - 1, out.layout.width, out.layout.height, request.shutter},
        request.map, request.scale, request.offset, request.threads, out.pixels.data());
    return {};
  }

  Result<void> render_view(const ViewSettings& settings, Image& out) override {
    if (volume_.size() == 0) return bad_input("software renderer: a volume view needs at least one frame");
    // Built on the first view after a push (its brick map reads every voxel
    // once) and kept for further views of the same frames.
    if (!viewer_) {
      time_order_ = volume_.view();
      viewer_ = std::make_unique<SoftwareVolumeViewer>(time_order_, settings.threads);
    }
    return viewer_->render(settings, out);
  }

 private:
  Volume volume_;
  VolumeView time_order_;
  std::unique_ptr<SoftwareVolumeViewer> viewer_;
  std::vector<const std::uint8_t*> ages_;  // age-ordered, clamped to the frames held
};

}  // namespace

std::unique_ptr<Renderer> make_software_renderer() {
  return std::make_unique<SoftwareRenderer>();
}

}  // namespace stfx
