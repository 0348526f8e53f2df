// Internal: small helpers shared by video.cpp (reader) and video_writer.cpp.
#pragma once

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/frame.h>
#include <libavutil/log.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include <array>
#include <cerrno>
#include <memory>
#include <mutex>
#include <string>

namespace stfx::io::ffmpeg {

// AVERROR_EOF and AVERROR(EAGAIN) without the macros' old-style casts.
inline constexpr int kEof = -static_cast<int>(static_cast<unsigned>('E') | (static_cast<unsigned>('O') << 8) |
                                              (static_cast<unsigned>('F') << 16) | (static_cast<unsigned>(' ') << 24));
inline constexpr int kAgain = -EAGAIN;
static_assert(kEof == AVERROR_EOF && kAgain == AVERROR(EAGAIN));

inline std::string error_text(int code) {
  std::array<char, AV_ERROR_MAX_STRING_SIZE> text{};
  if (av_strerror(code, text.data(), text.size()) < 0) return "error " + std::to_string(code);
  return text.data();
}

struct FrameDeleter {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketDeleter {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct CodecDeleter {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct SwsDeleter {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};
using FramePtr = std::unique_ptr<AVFrame, FrameDeleter>;
using PacketPtr = std::unique_ptr<AVPacket, PacketDeleter>;
using CodecPtr = std::unique_ptr<AVCodecContext, CodecDeleter>;
using SwsPtr = std::unique_ptr<SwsContext, SwsDeleter>;

// The swscale matrix (SWS_CS_*) of a stream's colour space. Untagged streams
// get the usual convention: BT.601 below 720 lines, BT.709 from 720 up.
inline int sws_matrix(AVColorSpace space, int height) {
  switch (space) {
    case AVCOL_SPC_BT709:
      return SWS_CS_ITU709;
    case AVCOL_SPC_FCC:
      return SWS_CS_FCC;
    case AVCOL_SPC_BT470BG:
    case AVCOL_SPC_SMPTE170M:
      return SWS_CS_ITU601;
    case AVCOL_SPC_SMPTE240M:
      return SWS_CS_SMPTE240M;
    case AVCOL_SPC_BT2020_NCL:
    case AVCOL_SPC_BT2020_CL:
      return SWS_CS_BT2020;
    default:
      return height >= 720 ? SWS_CS_ITU709 : SWS_CS_ITU601;
  }
}

// True for YUV pixel formats (not RGB, not grey), where the matrix and range matter.
inline bool is_yuv(AVPixelFormat format) {
  const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(format);
  return desc != nullptr && (desc->flags & AV_PIX_FMT_FLAG_RGB) == 0 && desc->nb_components >= 3;
}

// FFmpeg's own log lines (a corrupt file makes the decoder print several,
// without the file's name) never reach stderr: they are kept, and the message
// stfx returns quotes the last one (take_log()). Installed once, by every
// reader and writer.
void quiet_logs();
// "; FFmpeg: h264: no frame!" for the last error FFmpeg logged since the last
// call, or "" when it logged none.
std::string take_log();

inline constexpr int kSwsFlags = SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT | SWS_FULL_CHR_H_INP;

}  // namespace stfx::io::ffmpeg
