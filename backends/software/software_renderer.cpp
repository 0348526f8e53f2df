#include "software/software_renderer.h"

#include "core/memory_budget.h"
#include "stv/volume.h"

namespace stfx {
namespace {

class SoftwareRenderer final : public Renderer {
 public:
  [[nodiscard]] const char* name() const override { return "software"; }

  Result<void> allocate(const PlaneLayout& layout, int capacity) override {
    if (capacity < 1) return bad_input("software renderer: capacity must be at least 1");
    MemoryBudget budget = MemoryBudget::from_physical_ram();
    auto volume = Volume::create(layout, static_cast<std::size_t>(capacity), budget, "software renderer");
    if (!volume) return volume.error();
    volume_ = std::move(volume.value());
    return {};
  }

  Result<void> push(const std::uint8_t* pixels) override {
    if (volume_.capacity() == 0) return internal_error("software renderer: push before allocate");
    volume_.push(pixels);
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

 private:
  Volume volume_;
};

}  // namespace

std::unique_ptr<Renderer> make_software_renderer() {
  return std::make_unique<SoftwareRenderer>();
}

}  // namespace stfx
