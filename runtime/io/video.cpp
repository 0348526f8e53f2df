// Video files through FFmpeg: the reader. The writer is in video_writer.cpp.
//
// The first video stream (cover art excluded) is decoded and every frame is
// converted to packed RGB24 with swscale (bicubic, accurate rounding, full
// chroma interpolation). For YUV sources the conversion honours the frame's
// tags: colour range (limited unless tagged full or a yuvj* format) and matrix
// (BT.601 / BT.709 / SMPTE 240M / FCC / BT.2020 as tagged; untagged: BT.601
// below 720 lines, BT.709 otherwise). Primaries and transfer are not
// converted, nor are sample aspect ratio or rotation metadata applied.
#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>

#include "io/ffmpeg_util.h"
#include "io/readers_writers.h"

namespace stfx::io {

namespace {

using namespace ffmpeg;  // NOLINT(google-build-using-namespace): internal helpers

struct InputDeleter {
  void operator()(AVFormatContext* c) const { avformat_close_input(&c); }
};
using InputPtr = std::unique_ptr<AVFormatContext, InputDeleter>;

Result<InputPtr> open_input(const std::string& path) {
  AVFormatContext* raw = nullptr;
  AVDictionary* options = nullptr;
  // A plain local file: no protocol prefixes, no network references.
  av_dict_set(&options, "protocol_whitelist", "file", 0);
  const std::string url = "file:" + path;
  int ret = avformat_open_input(&raw, url.c_str(), nullptr, &options);
  av_dict_free(&options);
  if (ret < 0) return bad_input(path + ": not a video file FFmpeg can read (" + error_text(ret) + ")");
  InputPtr input(raw);
  ret = avformat_find_stream_info(raw, nullptr);
  if (ret < 0) return bad_input(path + ": cannot read the stream information (" + error_text(ret) + ")");
  return input;
}

int first_video_stream(const AVFormatContext* input) {
  for (unsigned i = 0; i < input->nb_streams; ++i) {
    const AVStream* stream = input->streams[i];
    if (stream->codecpar->codec_type == AVMEDIA_TYPE_VIDEO &&
        (stream->disposition & AV_DISPOSITION_ATTACHED_PIC) == 0) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

// Other streams are not demuxed at all.
void discard_other_streams(AVFormatContext* input, int keep) {
  for (unsigned i = 0; i < input->nb_streams; ++i) {
    if (static_cast<int>(i) != keep) input->streams[i]->discard = AVDISCARD_ALL;
  }
}

std::string upper(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::toupper(c); });
  return text;
}

std::string codec_label(AVCodecID id) {
  switch (id) {
    case AV_CODEC_ID_H264:
      return "H.264";
    case AV_CODEC_ID_HEVC:
      return "HEVC";
    case AV_CODEC_ID_MPEG4:
      return "MPEG-4 Part 2";
    case AV_CODEC_ID_MPEG2VIDEO:
      return "MPEG-2";
    case AV_CODEC_ID_MJPEG:
      return "Motion JPEG";
    case AV_CODEC_ID_PRORES:
      return "ProRes";
    default:
      return upper(avcodec_get_name(id));
  }
}

double stream_fps(const AVStream* stream) {
  for (const AVRational rate : {stream->avg_frame_rate, stream->r_frame_rate}) {
    if (rate.num > 0 && rate.den > 0) {
      const double fps = av_q2d(rate);
      if (fps > 0.0 && fps <= 10000.0) return fps;
    }
  }
  return 25.0;
}

bool is_full_range_format(AVPixelFormat format) {
  return format == AV_PIX_FMT_YUVJ420P || format == AV_PIX_FMT_YUVJ422P || format == AV_PIX_FMT_YUVJ444P ||
         format == AV_PIX_FMT_YUVJ440P || format == AV_PIX_FMT_YUVJ411P;
}

class VideoReader final : public FrameReader {
 public:
  static Result<std::unique_ptr<FrameReader>> open(const std::string& path) {
    std::unique_ptr<VideoReader> reader(new VideoReader(path));
    STFX_TRY(reader->init());
    return std::unique_ptr<FrameReader>(std::move(reader));
  }

  [[nodiscard]] const StreamInfo& info() const override { return info_; }

  Result<bool> read(Frame& frame) override {
    auto got = decode_next();
    if (!got || !*got) return got;
    const AVFrame* decoded = decoded_.get();
    const int width = info_.format.width;
    const int height = info_.format.height;
    if (decoded->width != width || decoded->height != height) {
      return bad_input(path_ + ": frame " + std::to_string(returned_ - 1) + ": size changes from " +
                       std::to_string(width) + "x" + std::to_string(height) + " to " + std::to_string(decoded->width) +
                       "x" + std::to_string(decoded->height) + " (not supported)");
    }
    STFX_TRY(ensure_converter(static_cast<AVPixelFormat>(decoded->format), decoded->color_range, decoded->colorspace));
    const int rows = sws_scale(sws_.get(), decoded->data, decoded->linesize, 0, height, rgb_->data, rgb_->linesize);
    if (rows != height)
      return internal_error(path_ + ": frame " + std::to_string(returned_ - 1) + ": RGB conversion failed");
    if (!(frame.format == info_.format)) frame.allocate(info_.format);
    Image& plane = frame.planes[0];
    const std::size_t row_bytes = plane.layout.row_bytes();
    for (int y = 0; y < height; ++y) {
      std::memcpy(plane.row(y), rgb_->data[0] + static_cast<std::ptrdiff_t>(y) * rgb_->linesize[0], row_bytes);
    }
    return true;
  }

  // Decodes and drops: no RGB conversion.
  Result<void> skip(std::size_t count) override {
    for (std::size_t i = 0; i < count; ++i) {
      auto got = decode_next();
      if (!got) return got.error();
      if (!*got) break;
    }
    return {};
  }

 private:
  explicit VideoReader(std::string path) : path_(std::move(path)) {}

  Result<void> init() {
    auto input = open_input(path_);
    if (!input) return input.error();
    input_ = std::move(*input);
    stream_ = first_video_stream(input_.get());
    if (stream_ < 0) return bad_input(path_ + ": has no video stream");
    const AVStream* stream = input_->streams[stream_];
    const AVCodecParameters* par = stream->codecpar;
    STFX_TRY(validate_frame_size(path_, par->width, par->height));
    const AVCodec* decoder = avcodec_find_decoder(par->codec_id);
    if (decoder == nullptr) {
      return bad_input(path_ + ": no decoder for the video codec '" + avcodec_get_name(par->codec_id) + "'");
    }

    info_.format = FrameFormat{par->width, par->height, ColourModel::Rgb};
    info_.fps = stream_fps(stream);
    std::string container = std::filesystem::path(path_).extension().string();
    container = container.size() > 1 ? upper(container.substr(1)) : std::string(input_->iformat->name);
    info_.description = codec_label(par->codec_id) + " in " + container;

    if (stream->nb_frames > 0) {
      info_.frame_count = static_cast<std::size_t>(stream->nb_frames);
    } else {
      // The container does not say: count the packets once, then start again.
      info_.frame_count = count_packets();
      auto again = open_input(path_);
      if (!again) return again.error();
      input_ = std::move(*again);
      if (first_video_stream(input_.get()) != stream_) return bad_input(path_ + ": changed while being opened");
      stream = input_->streams[stream_];
      par = stream->codecpar;
    }
    discard_other_streams(input_.get(), stream_);

    decoder_.reset(avcodec_alloc_context3(decoder));
    packet_.reset(av_packet_alloc());
    decoded_.reset(av_frame_alloc());
    rgb_.reset(av_frame_alloc());
    if (!decoder_ || !packet_ || !decoded_ || !rgb_) return internal_error(path_ + ": out of memory");
    int ret = avcodec_parameters_to_context(decoder_.get(), par);
    if (ret < 0) return bad_input(path_ + ": bad codec parameters (" + error_text(ret) + ")");
    decoder_->pkt_timebase = stream->time_base;
    decoder_->thread_count = 0;  // as many as there are cores
    ret = avcodec_open2(decoder_.get(), decoder, nullptr);
    if (ret < 0) return bad_input(path_ + ": cannot open the " + decoder->name + " decoder (" + error_text(ret) + ")");

    rgb_->format = AV_PIX_FMT_RGB24;
    rgb_->width = info_.format.width;
    rgb_->height = info_.format.height;
    ret = av_frame_get_buffer(rgb_.get(), 0);
    if (ret < 0) return internal_error(path_ + ": cannot allocate a frame (" + error_text(ret) + ")");
    if (decoder_->pix_fmt != AV_PIX_FMT_NONE) {
      STFX_TRY(ensure_converter(decoder_->pix_fmt, decoder_->color_range, decoder_->colorspace));
    }
    return {};
  }

  std::size_t count_packets() {
    std::size_t count = 0;
    AVFormatContext* input = input_.get();
    discard_other_streams(input, stream_);
    AVPacket* packet = av_packet_alloc();
    if (packet == nullptr) return 0;
    while (av_read_frame(input, packet) >= 0) {
      if (packet->stream_index == stream_) ++count;
      av_packet_unref(packet);
    }
    av_packet_free(&packet);
    return count;
  }

  Result<void> ensure_converter(AVPixelFormat format, AVColorRange range, AVColorSpace space) {
    if (sws_ && format == sws_format_ && range == sws_range_ && space == sws_space_) return {};
    const int width = info_.format.width;
    const int height = info_.format.height;
    SwsContext* context = sws_getCachedContext(sws_.release(), width, height, format, width, height, AV_PIX_FMT_RGB24,
                                               kSwsFlags, nullptr, nullptr, nullptr);
    if (context == nullptr) {
      const char* name = av_get_pix_fmt_name(format);
      return bad_input(path_ + ": cannot convert the pixel format " + (name ? name : "(unknown)") + " to RGB");
    }
    sws_.reset(context);
    if (is_yuv(format)) {
      const int full_range = (range == AVCOL_RANGE_JPEG || is_full_range_format(format)) ? 1 : 0;
      sws_setColorspaceDetails(context, sws_getCoefficients(sws_matrix(space, height)), full_range,
                               sws_getCoefficients(SWS_CS_DEFAULT), 1, 0, 1 << 16, 1 << 16);
    }
    sws_format_ = format;
    sws_range_ = range;
    sws_space_ = space;
    return {};
  }

  // Leaves the next decoded frame in decoded_; false at the end.
  Result<bool> decode_next() {
    while (!at_end_) {
      int ret = avcodec_receive_frame(decoder_.get(), decoded_.get());
      if (ret >= 0) {
        ++returned_;
        return true;
      }
      if (ret == kEof) break;
      if (ret != kAgain) {
        return bad_input(path_ + ": frame " + std::to_string(returned_) + ": cannot decode (" + error_text(ret) + ")");
      }
      if (draining_) break;
      ret = av_read_frame(input_.get(), packet_.get());
      if (ret == kEof) {
        draining_ = true;
        ret = avcodec_send_packet(decoder_.get(), nullptr);  // flush: the decoder's delayed frames follow
        if (ret < 0 && ret != kEof) {
          return bad_input(path_ + ": frame " + std::to_string(returned_) + ": cannot decode (" + error_text(ret) +
                           ")");
        }
        continue;
      }
      if (ret == kAgain) continue;
      if (ret < 0) {
        return bad_input(path_ + ": frame " + std::to_string(returned_) + ": cannot read the file (" + error_text(ret) +
                         ")");
      }
      if (packet_->stream_index != stream_) {
        av_packet_unref(packet_.get());
        continue;
      }
      ret = avcodec_send_packet(decoder_.get(), packet_.get());
      av_packet_unref(packet_.get());
      if (ret < 0 && ret != kAgain) {
        return bad_input(path_ + ": frame " + std::to_string(returned_) + ": cannot decode (" + error_text(ret) + ")");
      }
    }
    at_end_ = true;
    return false;
  }

  std::string path_;
  InputPtr input_;
  int stream_ = -1;
  CodecPtr decoder_;
  PacketPtr packet_;
  FramePtr decoded_;
  FramePtr rgb_;  // swscale output; padded, then copied into the packed rows of the Frame
  SwsPtr sws_;
  AVPixelFormat sws_format_ = AV_PIX_FMT_NONE;
  AVColorRange sws_range_ = AVCOL_RANGE_UNSPECIFIED;
  AVColorSpace sws_space_ = AVCOL_SPC_UNSPECIFIED;
  StreamInfo info_;
  std::size_t returned_ = 0;  // frames decoded so far
  bool draining_ = false;
  bool at_end_ = false;
};

}  // namespace

Result<std::unique_ptr<FrameReader>> open_video_reader(const std::string& path) {
  ffmpeg::quiet_logs();
  return VideoReader::open(path);
}

}  // namespace stfx::io
