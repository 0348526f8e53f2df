#include "sampling/frame_sampler.h"

#include "sampling/colour.h"

namespace stfx {

FrameSampler::FrameSampler(std::vector<Renderer*> components, const FrameFormat& source, const FrameFormat& output,
                           Interpolation interpolation, std::uint8_t background_level, int threads)
    : components_(std::move(components)), source_(source), output_(output) {
  luma_settings_.interpolation = interpolation;
  luma_settings_.threads = threads;
  chroma_settings_ = luma_settings_;
  if (source.model == ColourModel::Yuv420) {
    luma_settings_.background.fill(grey_to_y(background_level));
    chroma_settings_.background.fill(128);
  } else {
    luma_settings_.background.fill(background_level);
  }

  const ColourModel from = source.model;
  const ColourModel to = output.model;
  // Cases that sample straight into the output: same model, or YUV -> RGB(A)
  // (chroma sampled at full resolution into scratch, converted per pixel),
  // YUV -> grey (luma only).
  convert_ = from != to;
  if (from == ColourModel::Yuv420 && to != ColourModel::Yuv420) {
    // Y, U, V all at output resolution, one channel each.
    scratch_.format = FrameFormat{output.width, output.height, ColourModel::Yuv420};
    for (auto& plane : scratch_.planes) plane.allocate({output.width, output.height, 1});
  } else if (convert_) {
    scratch_.allocate(FrameFormat{output.width, output.height, from});
  }
}

std::uint64_t FrameSampler::scratch_bytes(const FrameFormat& source, const FrameFormat& output) {
  if (source.model == output.model) return 0;
  const auto pixels = static_cast<std::uint64_t>(output.width) * static_cast<std::uint64_t>(output.height);
  if (source.model == ColourModel::Yuv420) return 3 * pixels;  // Y, U, V at output resolution
  return FrameFormat{output.width, output.height, source.model}.frame_bytes();
}

Result<void> FrameSampler::sample(const Plane& plane, Frame& out) {
  if (components_.size() != static_cast<std::size_t>(source_.plane_count())) {
    return internal_error("frame sampler: one renderer per component of the clip");
  }
  const ColourModel from = source_.model;
  const ColourModel to = output_.model;
  if (from != ColourModel::Yuv420) {
    Frame& target = convert_ ? scratch_ : out;
    STFX_TRY(components_[0]->resample(plane, luma_settings_, target.planes[0]));
    if (convert_) convert_frame(scratch_, out, luma_settings_.threads);
    return {};
  }
  if (to == ColourModel::Yuv420) {
    STFX_TRY(components_[0]->resample(plane, luma_settings_, out.planes[0]));
    const Plane chroma = subsampled_plane(plane, 2, 2, 2);
    STFX_TRY(components_[1]->resample(chroma, chroma_settings_, out.planes[1]));
    return components_[2]->resample(chroma, chroma_settings_, out.planes[2]);
  }
  STFX_TRY(components_[0]->resample(plane, luma_settings_, scratch_.planes[0]));
  const int channels = out.format.channels();
  if (to == ColourModel::Grey || to == ColourModel::GreyAlpha) {  // luma only
    grey_from_luma(out);
    return {};
  }
  const Plane chroma = subsampled_plane(plane, 2, 2, 1);
  STFX_TRY(components_[1]->resample(chroma, chroma_settings_, scratch_.planes[1]));
  STFX_TRY(components_[2]->resample(chroma, chroma_settings_, scratch_.planes[2]));
#pragma omp parallel for schedule(static) num_threads(luma_settings_.threads) if (luma_settings_.threads > 1)
  for (int j = 0; j < output_.height; ++j) {
    yuv_planes_to_rgb(scratch_.planes[0].row(j), scratch_.planes[1].row(j), scratch_.planes[2].row(j),
                      out.planes[0].row(j), output_.width, channels);
  }
  return {};
}

void FrameSampler::grey_from_luma(Frame& out) const {
  const int channels = out.format.channels();
  const std::uint8_t* y = scratch_.planes[0].pixels.data();
  std::uint8_t* dst = out.planes[0].pixels.data();
  const std::size_t count = static_cast<std::size_t>(output_.width) * output_.height;
  for (std::size_t k = 0; k < count; ++k, dst += channels) {
    dst[0] = y_to_grey(y[k]);
    if (channels == 2) dst[1] = 255;
  }
}

std::pair<int, int> FrameSampler::chroma_size() const {
  if (source_.model != ColourModel::Yuv420) return {0, 0};
  const ColourModel to = output_.model;
  if (to == ColourModel::Yuv420) return {(output_.width + 1) / 2, (output_.height + 1) / 2};
  if (to == ColourModel::Grey || to == ColourModel::GreyAlpha) return {0, 0};
  return {output_.width, output_.height};
}

Result<void> FrameSampler::sample(const SurfaceGrid& luma, const SurfaceGrid* chroma, Frame& out) {
  if (components_.size() != static_cast<std::size_t>(source_.plane_count())) {
    return internal_error("frame sampler: one renderer per component of the clip");
  }
  const auto [cw, ch] = chroma_size();
  if (cw > 0 && (chroma == nullptr || chroma->width != cw || chroma->height != ch)) {
    return internal_error("frame sampler: a YUV clip's surface frame needs its chroma grid");
  }
  const ColourModel from = source_.model;
  const ColourModel to = output_.model;
  if (from != ColourModel::Yuv420) {
    Frame& target = convert_ ? scratch_ : out;
    STFX_TRY(components_[0]->resample_points(luma, luma_settings_, target.planes[0]));
    if (convert_) convert_frame(scratch_, out, luma_settings_.threads);
    return {};
  }
  if (to == ColourModel::Yuv420) {
    STFX_TRY(components_[0]->resample_points(luma, luma_settings_, out.planes[0]));
    STFX_TRY(components_[1]->resample_points(*chroma, chroma_settings_, out.planes[1]));
    return components_[2]->resample_points(*chroma, chroma_settings_, out.planes[2]);
  }
  STFX_TRY(components_[0]->resample_points(luma, luma_settings_, scratch_.planes[0]));
  if (cw == 0) {
    grey_from_luma(out);
    return {};
  }
  STFX_TRY(components_[1]->resample_points(*chroma, chroma_settings_, scratch_.planes[1]));
  STFX_TRY(components_[2]->resample_points(*chroma, chroma_settings_, scratch_.planes[2]));
  const int channels = out.format.channels();
#pragma omp parallel for schedule(static) num_threads(luma_settings_.threads) if (luma_settings_.threads > 1)
  for (int j = 0; j < output_.height; ++j) {
    yuv_planes_to_rgb(scratch_.planes[0].row(j), scratch_.planes[1].row(j), scratch_.planes[2].row(j),
                      out.planes[0].row(j), output_.width, channels);
  }
  return {};
}

}  // namespace stfx
