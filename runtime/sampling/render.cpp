#include "sampling/render.h"

#include "sampling/colour.h"

namespace stfx {

FrameRenderer::FrameRenderer(const Clip& clip, FrameFormat output, Interpolation interpolation,
                             std::uint8_t background_level, int threads)
    : clip_(clip), output_(output) {
  luma_settings_.interpolation = interpolation;
  luma_settings_.threads = threads;
  chroma_settings_ = luma_settings_;
  if (clip.format.model == ColourModel::Yuv420) {
    luma_settings_.background.fill(grey_to_y(background_level));
    chroma_settings_.background.fill(128);
  } else {
    luma_settings_.background.fill(background_level);
  }

  const ColourModel from = clip.format.model;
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

void FrameRenderer::render(const Plane& plane, Frame& out) {
  const ColourModel from = clip_.format.model;
  const ColourModel to = output_.model;
  if (from != ColourModel::Yuv420) {
    Frame& target = convert_ ? scratch_ : out;
    resample(clip_.components[0].view(), plane, target.planes[0], luma_settings_);
    if (convert_) convert_frame(scratch_, out, luma_settings_.threads);
    return;
  }
  if (to == ColourModel::Yuv420) {
    resample(clip_.components[0].view(), plane, out.planes[0], luma_settings_);
    const Plane chroma = subsampled_plane(plane, 2, 2, 2);
    resample(clip_.components[1].view(), chroma, out.planes[1], chroma_settings_);
    resample(clip_.components[2].view(), chroma, out.planes[2], chroma_settings_);
    return;
  }
  resample(clip_.components[0].view(), plane, scratch_.planes[0], luma_settings_);
  const int channels = out.format.channels();
  if (to == ColourModel::Grey || to == ColourModel::GreyAlpha) {  // luma only
    const std::uint8_t* y = scratch_.planes[0].pixels.data();
    std::uint8_t* dst = out.planes[0].pixels.data();
    const std::size_t count = static_cast<std::size_t>(output_.width) * output_.height;
    for (std::size_t k = 0; k < count; ++k, dst += channels) {
      dst[0] = y_to_grey(y[k]);
      if (channels == 2) dst[1] = 255;
    }
    return;
  }
  const Plane chroma = subsampled_plane(plane, 2, 2, 1);
  resample(clip_.components[1].view(), chroma, scratch_.planes[1], chroma_settings_);
  resample(clip_.components[2].view(), chroma, scratch_.planes[2], chroma_settings_);
#pragma omp parallel for schedule(static) num_threads(luma_settings_.threads) if (luma_settings_.threads > 1)
  for (int j = 0; j < output_.height; ++j) {
    yuv_planes_to_rgb(scratch_.planes[0].row(j), scratch_.planes[1].row(j), scratch_.planes[2].row(j),
                      out.planes[0].row(j), output_.width, channels);
  }
}

}  // namespace stfx
