// Video files through FFmpeg: the reader. The writer is in video_writer.cpp.
//
// The first video stream (cover art excluded) is decoded and every frame is
// converted with swscale (bicubic, accurate rounding, full chroma
// interpolation) to packed 8-bit pixels of the stream's kind: grey for grey
// sources, grey+alpha, RGBA where the source has alpha, RGB otherwise. For YUV
// sources the conversion honours the frame's tags: colour range (limited
// unless tagged full or a yuvj* format) and matrix (BT.601 / BT.709 / SMPTE
// 240M / FCC / BT.2020 as tagged; untagged: BT.601 below 720 lines, BT.709
// otherwise). Primaries and transfer are not converted, nor is the sample
// aspect ratio applied. The display matrix (rotation, flips) is applied as
// ffmpeg's autorotate does, unless the caller opts out.
//
// The frame count is what will decode: one demux pass counts the packets an
// edit list keeps (video_probe.h), and the same pass gives the frame rate, the
// mean of the timestamps, by one rule for every container.
#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>

#include "io/ffmpeg_util.h"
#include "io/readers_writers.h"
#include "io/video_probe.h"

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
  if (ret < 0) return bad_input(path + ": not a video file FFmpeg can read (" + error_text(ret) + take_log() + ")");
  InputPtr input(raw);
  ret = avformat_find_stream_info(raw, nullptr);
  if (ret < 0) return bad_input(path + ": cannot read the stream information (" + error_text(ret) + take_log() + ")");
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

std::vector<double> stated_rates(const AVStream* stream) {
  std::vector<double> rates;
  for (const AVRational rate : {stream->avg_frame_rate, stream->r_frame_rate}) {
    if (rate.num > 0 && rate.den > 0) rates.push_back(av_q2d(rate));
  }
  return rates;
}

// The packed 8-bit layout a source's pixels are converted to.
struct Target {
  ColourModel model = ColourModel::Rgb;
  AVPixelFormat format = AV_PIX_FMT_RGB24;
};

Target target_for(AVPixelFormat source) {
  const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(source);
  if (desc == nullptr) return {};
  const bool alpha = (desc->flags & AV_PIX_FMT_FLAG_ALPHA) != 0;
  if (desc->nb_components == 1) return {ColourModel::Grey, AV_PIX_FMT_GRAY8};
  if (desc->nb_components == 2 && alpha) return {ColourModel::GreyAlpha, AV_PIX_FMT_YA8};
  if (alpha) return {ColourModel::Rgba, AV_PIX_FMT_RGBA};
  return {};
}

int source_bits(AVPixelFormat format) {
  const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(format);
  if (desc == nullptr || desc->nb_components == 0) return 8;
  int bits = 0;
  for (int c = 0; c < desc->nb_components; ++c) bits = std::max(bits, desc->comp[c].depth);
  return bits;
}

bool is_full_range_format(AVPixelFormat format) {
  return format == AV_PIX_FMT_YUVJ420P || format == AV_PIX_FMT_YUVJ422P || format == AV_PIX_FMT_YUVJ444P ||
         format == AV_PIX_FMT_YUVJ440P || format == AV_PIX_FMT_YUVJ411P;
}

class VideoReader final : public FrameReader {
 public:
  static Result<std::unique_ptr<FrameReader>> open(const std::string& path, bool autorotate) {
    std::unique_ptr<VideoReader> reader(new VideoReader(path, autorotate));
    STFX_TRY(reader->init());
    return std::unique_ptr<FrameReader>(std::move(reader));
  }

  [[nodiscard]] const StreamInfo& info() const override { return info_; }

  Result<bool> read(Frame& frame) override {
    auto got = decode_next();
    if (!got || !*got) return got;
    const AVFrame* decoded = decoded_.get();
    const int width = stored_width_;
    const int height = stored_height_;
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
    if (!orientation_.identity()) {
      apply_orientation(orientation_, rgb_->data[0], rgb_->linesize[0], width, height, plane.layout.channels,
                        plane.pixels.data());
      return true;
    }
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
  VideoReader(std::string path, bool autorotate) : path_(std::move(path)), autorotate_(autorotate) {}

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

    const auto source_format = static_cast<AVPixelFormat>(par->format);
    target_ = target_for(source_format);
    stored_width_ = par->width;
    stored_height_ = par->height;
    info_.format = FrameFormat{par->width, par->height, target_.model};
    info_.source_bits = source_bits(source_format);
    STFX_TRY(read_orientation(stream));
    std::string container = std::filesystem::path(path_).extension().string();
    container = container.size() > 1 ? upper(container.substr(1)) : std::string(input_->iformat->name);
    info_.description = codec_label(par->codec_id) + " in " + container;

    // Count what will decode (an edit list's pre-roll is decoded but never
    // shown; the container's sample count includes it), then start again.
    discard_other_streams(input_.get(), stream_);
    const PacketScan scan = scan_packets(input_.get(), stream_);
    info_.frame_count = scan.frames;
    info_.fps = mean_frame_rate(scan.times, stated_rates(stream));
    auto again = open_input(path_);
    if (!again) return again.error();
    input_ = std::move(*again);
    if (first_video_stream(input_.get()) != stream_) return bad_input(path_ + ": changed while being opened");
    stream = input_->streams[stream_];
    par = stream->codecpar;
    discard_other_streams(input_.get(), stream_);

    decoder_.reset(avcodec_alloc_context3(decoder));
    packet_.reset(av_packet_alloc());
    decoded_.reset(av_frame_alloc());
    rgb_.reset(av_frame_alloc());
    if (!decoder_ || !packet_ || !decoded_ || !rgb_) return internal_error(path_ + ": out of memory");
    int ret = avcodec_parameters_to_context(decoder_.get(), par);
    if (ret < 0) return bad_input(path_ + ": bad codec parameters (" + error_text(ret) + take_log() + ")");
    decoder_->pkt_timebase = stream->time_base;
    decoder_->thread_count = 0;  // as many as there are cores
    ret = avcodec_open2(decoder_.get(), decoder, nullptr);
    if (ret < 0)
      return bad_input(path_ + ": cannot open the " + decoder->name + " decoder (" + error_text(ret) + take_log() +
                       ")");

    rgb_->format = target_.format;
    rgb_->width = stored_width_;
    rgb_->height = stored_height_;
    ret = av_frame_get_buffer(rgb_.get(), 0);
    if (ret < 0) return internal_error(path_ + ": cannot allocate a frame (" + error_text(ret) + take_log() + ")");
    if (decoder_->pix_fmt != AV_PIX_FMT_NONE) {
      STFX_TRY(ensure_converter(decoder_->pix_fmt, decoder_->color_range, decoder_->colorspace));
    }
    return {};
  }

  // The display matrix, applied (autorotate) or only described.
  Result<void> read_orientation(const AVStream* stream) {
    const auto* matrix = reinterpret_cast<const std::int32_t*>(  // NOLINT(cppcoreguidelines-pro-type-reinterpret-cast)
        av_stream_get_side_data(stream, AV_PKT_DATA_DISPLAYMATRIX, nullptr));
    double degrees = 0.0;
    const auto found = orientation_from_display_matrix(matrix, degrees);
    if (!found) {
      info_.display_transform = "rotated " + std::to_string(static_cast<int>(degrees)) +
                                " degrees (only multiples of 90 are applied; shown as stored)";
      return {};
    }
    if (found->identity()) return {};
    info_.display_transform = found->describe();
    if (!autorotate_) return {};
    orientation_ = *found;
    info_.display_transform_applied = true;
    if (orientation_.swaps_axes()) std::swap(info_.format.width, info_.format.height);
    return {};
  }

  Result<void> ensure_converter(AVPixelFormat format, AVColorRange range, AVColorSpace space) {
    if (sws_ && format == sws_format_ && range == sws_range_ && space == sws_space_) return {};
    const int width = stored_width_;
    const int height = stored_height_;
    SwsContext* context = sws_getCachedContext(sws_.release(), width, height, format, width, height, target_.format,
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
        return bad_input(path_ + ": frame " + std::to_string(returned_) + ": cannot decode (" + error_text(ret) +
                         take_log() + ")");
      }
      if (draining_) break;
      ret = av_read_frame(input_.get(), packet_.get());
      if (ret == kEof) {
        draining_ = true;
        ret = avcodec_send_packet(decoder_.get(), nullptr);  // flush: the decoder's delayed frames follow
        if (ret < 0 && ret != kEof) {
          return bad_input(path_ + ": frame " + std::to_string(returned_) + ": cannot decode (" + error_text(ret) +
                           take_log() + ")");
        }
        continue;
      }
      if (ret == kAgain) continue;
      if (ret < 0) {
        return bad_input(path_ + ": frame " + std::to_string(returned_) + ": cannot read the file (" + error_text(ret) +
                         take_log() + ")");
      }
      if (packet_->stream_index != stream_) {
        av_packet_unref(packet_.get());
        continue;
      }
      ret = avcodec_send_packet(decoder_.get(), packet_.get());
      av_packet_unref(packet_.get());
      if (ret < 0 && ret != kAgain) {
        return bad_input(path_ + ": frame " + std::to_string(returned_) + ": cannot decode (" + error_text(ret) +
                         take_log() + ")");
      }
    }
    at_end_ = true;
    return false;
  }

  std::string path_;
  bool autorotate_ = true;
  Target target_;
  int stored_width_ = 0;  // as decoded, before the display orientation
  int stored_height_ = 0;
  Orientation orientation_;
  InputPtr input_;
  int stream_ = -1;
  CodecPtr decoder_;
  PacketPtr packet_;
  FramePtr decoded_;
  FramePtr rgb_;  // swscale output; padded, then copied (oriented) into the packed rows of the Frame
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

Result<std::unique_ptr<FrameReader>> open_video_reader(const std::string& path, bool autorotate) {
  ffmpeg::quiet_logs();
  return VideoReader::open(path, autorotate);
}

}  // namespace stfx::io
