#include "object_surface.h"

#include <algorithm>

#include "geometry/surface_file.h"
#include "io/format.h"
#include "segment/object_compositor.h"

namespace stfx::cli {
namespace {

// The mask as a clip: grey for an interleaved clip, YUV 4:2:0 (its chroma
// planes the mask averaged down) for a YUV one.
Result<Clip> mask_clip(const Clip& clip, const std::vector<std::uint8_t>& mask, MemoryBudget& budget) {
  Clip out;
  const int w = clip.format.width;
  const int h = clip.format.height;
  const int depth = clip.depth();
  out.format = {w, h, clip.format.model == ColourModel::Yuv420 ? ColourModel::Yuv420 : ColourModel::Grey};
  out.fps = clip.fps;
  out.source = "the object's mask";
  for (int plane = 0; plane < out.format.plane_count(); ++plane) {
    const PlaneLayout layout = out.format.plane(plane);
    auto volume = Volume::create(layout, static_cast<std::size_t>(depth), budget, "the object's mask");
    if (!volume) return volume.error();
    const std::vector<std::uint8_t> planes =
        plane == 0 ? mask : resize_mask(mask, w, h, depth, layout.width, layout.height);
    const std::size_t bytes = layout.bytes();
    for (int t = 0; t < depth; ++t) volume->push(planes.data() + bytes * static_cast<std::size_t>(t));
    out.components.push_back(std::move(*volume));
  }
  return out;
}

}  // namespace

Result<std::unique_ptr<ObjectOnSurface>> ObjectOnSurface::open(const std::string& renderer,
                                                               const std::string& surface_file,
                                                               const std::string& input, const InputOptions& options,
                                                               const FrameRange& range, const Clip& clip,
                                                               const std::vector<std::uint8_t>& mask, int threads,
                                                               MemoryBudget& budget) {
  auto file = read_surface_file(surface_file, budget);
  if (!file) return file.error();
  std::unique_ptr<ObjectOnSurface> on(new ObjectOnSurface());
  const VolumeExtent extent{clip.format.width, clip.format.height, clip.depth()};
  for (auto* path : {&on->clip_path_, &on->mask_path_}) {
    auto made = SurfacePath::create(file->surfaces, file->between, clip.depth(), extent);
    if (!made) return bad_input(surface_file + ": " + made.error().message);
    *path = std::make_unique<SurfacePath>(std::move(*made));
  }
  // The renderers' own copy of the clip, loaded in the order they sample
  // fastest; the mask on more of the same kind.
  auto renderers = open_clip_renderers(renderer, clip.format.plane_count());
  if (!renderers) return renderers.error();
  on->clip_renderers_ = std::move(*renderers);
  auto reader = open_reader(input, options);
  if (!reader) return reader.error();
  auto copy = load_clip(**reader, input, range, budget, {},
                        on->clip_renderers_.first().preferred_order(Interpolation::Linear, clip.format.channels(), {}));
  if (!copy) return copy.error();
  STFX_TRY(hand_over(*copy, on->clip_renderers_));
  auto masks = mask_clip(clip, mask, budget);
  if (!masks) return masks.error();
  auto mask_renderers = open_clip_renderers(on->clip_renderers_.kind, masks->format.plane_count());
  if (!mask_renderers) return mask_renderers.error();
  on->mask_renderers_ = std::move(*mask_renderers);
  const FrameFormat mask_format = masks->format;
  STFX_TRY(hand_over(*masks, on->mask_renderers_));
  on->clip_sampler_ = std::make_unique<FrameSampler>(on->clip_renderers_.borrowed(), clip.format, clip.format,
                                                     Interpolation::Linear, 0, threads);
  on->mask_sampler_ = std::make_unique<FrameSampler>(on->mask_renderers_.borrowed(), mask_format, mask_format,
                                                     Interpolation::Linear, 0, threads);
  on->clip_frames_ = std::make_unique<SurfaceFrames>(*on->clip_path_, *on->clip_sampler_, threads);
  on->mask_frames_ = std::make_unique<SurfaceFrames>(*on->mask_path_, *on->mask_sampler_, threads);
  on->image_.allocate(clip.format);
  on->alpha_.allocate(mask_format);
  return on;
}

Result<void> ObjectOnSurface::sample(int k) {
  STFX_TRY(clip_frames_->sample(k, image_));
  return mask_frames_->sample(k, alpha_);
}

}  // namespace stfx::cli
