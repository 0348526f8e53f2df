#include "sampling/surface_frames.h"

namespace stfx {

SurfaceFrames::SurfaceFrames(SurfacePath& path, FrameSampler& sampler, int threads)
    : path_(path), sampler_(sampler), threads_(threads) {
  const FrameFormat& out = sampler.output_format();
  luma_.allocate(out.width, out.height);
  const auto [cw, ch] = sampler.chroma_size();
  if (cw > 0) {
    chroma_.allocate(cw, ch);
    // A half-size chroma output's pixel i covers luma output pixels 2i and
    // 2i + 1 (subsampled_plane()'s out_scale 2); a full-size one is the
    // luma output's pixel.
    const bool half = out.model == ColourModel::Yuv420;
    chroma_du_ = (half ? 2.0 : 1.0) / out.width;
    chroma_dv_ = (half ? 2.0 : 1.0) / out.height;
  }
}

std::uint64_t SurfaceFrames::grid_bytes(const FrameFormat& source, const FrameFormat& output) {
  const auto pixels = static_cast<std::uint64_t>(output.width) * static_cast<std::uint64_t>(output.height);
  const std::uint64_t per_pixel = 3 * sizeof(std::int32_t);
  return pixels * per_pixel * (source.model == ColourModel::Yuv420 ? 2 : 1);
}

Result<void> SurfaceFrames::sample(int k, Frame& out) {
  SurfacePath::FillOptions luma;
  luma.detect_plane = true;
  luma.threads = threads_;
  auto plane = path_.fill(k, luma, luma_);
  if (!plane) return plane.error();
  if (*plane) {
    ++plane_frames_;
    return sampler_.sample(**plane, out);
  }
  if (chroma_.width == 0) return sampler_.sample(luma_, nullptr, out);
  SurfacePath::FillOptions chroma;
  chroma.map = PointMap::component(2, 2);
  chroma.du = chroma_du_;
  chroma.dv = chroma_dv_;
  chroma.threads = threads_;
  auto filled = path_.fill(k, chroma, chroma_);
  if (!filled) return filled.error();
  return sampler_.sample(luma_, &chroma_, out);
}

}  // namespace stfx
