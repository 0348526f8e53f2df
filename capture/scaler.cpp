#include "scaler.h"

#include <array>
#include <cstdint>

#include "io/ffmpeg_util.h"

namespace stfx::capture {

void FrameScaler::ContextDeleter::operator()(SwsContext* context) const {
  sws_freeContext(context);
}

FrameScaler::FrameScaler(std::unique_ptr<SwsContext, ContextDeleter> context, FrameFormat from, FrameFormat to)
    : context_(std::move(context)), from_(from), to_(to) {}

FrameScaler::~FrameScaler() = default;

Result<FrameScaler> FrameScaler::create(const FrameFormat& from, const FrameFormat& to, const std::string& what) {
  if (from.model != ColourModel::Rgb || to.model != ColourModel::Rgb) {
    return internal_error(what + ": the scaler takes RGB frames only");
  }
  // swscale warns (at "info"/"warning") about unaligned rows of odd widths;
  // the speed loss is irrelevant here, so keep FFmpeg to errors like io/ does.
  io::ffmpeg::quiet_logs();
  SwsContext* context = sws_getContext(from.width, from.height, AV_PIX_FMT_RGB24, to.width, to.height, AV_PIX_FMT_RGB24,
                                       SWS_BILINEAR, nullptr, nullptr, nullptr);
  if (context == nullptr) {
    return internal_error(what + ": cannot scale " + std::to_string(from.width) + "x" + std::to_string(from.height) +
                          " to " + std::to_string(to.width) + "x" + std::to_string(to.height));
  }
  return FrameScaler(std::unique_ptr<SwsContext, ContextDeleter>(context), from, to);
}

void FrameScaler::scale(const Frame& in, Frame& out) const {
  out.allocate(to_);
  const std::array<const std::uint8_t*, 4> source{in.planes[0].pixels.data(), nullptr, nullptr, nullptr};
  const std::array<int, 4> source_stride{static_cast<int>(in.planes[0].layout.row_bytes()), 0, 0, 0};
  const std::array<std::uint8_t*, 4> target{out.planes[0].pixels.data(), nullptr, nullptr, nullptr};
  const std::array<int, 4> target_stride{static_cast<int>(out.planes[0].layout.row_bytes()), 0, 0, 0};
  sws_scale(context_.get(), source.data(), source_stride.data(), 0, from_.height, target.data(), target_stride.data());
}

}  // namespace stfx::capture
