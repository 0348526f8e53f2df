#include "null/null_renderer.h"

#include <cstring>

namespace stfx {
namespace {

class NullRenderer final : public Renderer {
 public:
  [[nodiscard]] const char* name() const override { return "null"; }
  Result<void> allocate(const PlaneLayout& /*layout*/, int capacity) override {
    capacity_ = capacity;
    depth_ = 0;
    return {};
  }
  Result<void> push(const std::uint8_t* /*pixels*/) override {
    if (depth_ < capacity_) ++depth_;
    return {};
  }
  [[nodiscard]] int depth() const override { return depth_; }
  [[nodiscard]] int capacity() const override { return capacity_; }
  Result<void> resample(const Plane& /*plane*/, const SampleSettings& settings, Image& out) override {
    const int c = out.layout.channels;
    for (std::size_t i = 0; i + static_cast<std::size_t>(c) <= out.pixels.size(); i += static_cast<std::size_t>(c)) {
      std::memcpy(out.pixels.data() + i, settings.background.data(), static_cast<std::size_t>(c));
    }
    return {};
  }

 private:
  int capacity_ = 0;
  int depth_ = 0;
};

}  // namespace

std::unique_ptr<Renderer> make_null_renderer() {
  return std::make_unique<NullRenderer>();
}

}  // namespace stfx
