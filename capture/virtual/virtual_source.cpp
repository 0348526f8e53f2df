#include "virtual/virtual_source.h"

#include <string>
#include <utility>

#include "io/binary_file.h"
#include "spec_params.h"

namespace stfx::capture {

namespace {

class VirtualSource final : public FrameSource {
 public:
  VirtualSource(SourceInfo info, std::unique_ptr<SceneRenderer> scene, std::uint64_t frames)
      : info_(std::move(info)), scene_(std::move(scene)), frames_(frames) {}

  [[nodiscard]] const SourceInfo& info() const override { return info_; }

  Result<bool> next(Frame& frame, double& timestamp) override {
    if (frames_ != 0 && index_ >= frames_) return false;
    frame.allocate(info_.format);  // a no-op when the caller did it (the contract)
    timestamp = static_cast<double>(index_) / info_.fps;
    scene_->render(timestamp, frame.planes[0]);
    ++index_;
    return true;
  }

 private:
  SourceInfo info_;
  std::unique_ptr<SceneRenderer> scene_;
  std::uint64_t frames_;
  std::uint64_t index_ = 0;
};

}  // namespace

Result<VirtualSourceOptions> virtual_source_options(const SourceSpec& spec) {
  VirtualSourceOptions options;
  if (spec.target == "shapes") {
    options.scene = VirtualScene::Shapes;
  } else if (spec.target == "walker") {
    options.scene = VirtualScene::Walker;
  } else if (spec.target == "noise") {
    options.scene = VirtualScene::Noise;
  } else {
    return spec_error(spec, "unknown scene '" + io::printable(spec.target) + "' (known: shapes, walker, noise)");
  }
  STFX_TRY(check_known_params(spec, {"size", "fps", "seed", "frames"}));
  auto size = size_param(spec, "size");
  if (!size) return size.error();
  options.size = size->value_or(options.size);
  auto fps = number_param(spec, "fps", kMinFps, kMaxFps);
  if (!fps) return fps.error();
  options.fps = fps->value_or(options.fps);
  auto seed = count_param(spec, "seed");
  if (!seed) return seed.error();
  options.seed = seed->value_or(options.seed);
  auto frames = count_param(spec, "frames");
  if (!frames) return frames.error();
  options.frames = frames->value_or(options.frames);
  return options;
}

Result<std::unique_ptr<FrameSource>> open_virtual_source(const SourceSpec& spec,
                                                         const SourceOpenOptions& open_options) {
  auto options = virtual_source_options(spec);
  if (!options) return options.error();
  Size2 size = options->size;
  if (open_options.size) size = Size2{open_options.size->first, open_options.size->second};
  SourceInfo info;
  info.format = FrameFormat{size.width, size.height, ColourModel::Rgb};
  info.fps = options->fps;
  info.live = false;
  info.description = "virtual:" + spec.target + " " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                     " at " + rate_text(options->fps) + " fps";
  return std::unique_ptr<FrameSource>(std::make_unique<VirtualSource>(
      std::move(info), make_scene(options->scene, size.width, size.height, options->seed), options->frames));
}

}  // namespace stfx::capture
