// Video files through FFmpeg: the writer. The reader is in video.cpp.
//
// Codec: OutputOptions::video_codec when given (a family: h264, hevc, vp9,
// av1, prores, ffv1, or an encoder name), else the container's usual one:
// VP9 (then AV1) in .webm, libx264 (CRF 18, preset medium) elsewhere where
// FFmpeg has it, else a lossless codec the container accepts (FFV1 in
// .mkv/.avi/.nut, PNG in .mp4/.mov). OutputOptions::crf sets the quality.
// Pixel format: libx264 takes yuv420p, or yuv444p (High 4:4:4 Predictive)
// when the width or height is odd, since 4:2:0 H.264 needs even sizes. Other
// encoders get the pixel format FFmpeg ranks least lossy for the source
// (FFV1: bgr0 for RGB, so RGB round-trips exactly; gray for grey; yuv420p for
// YUV). YUV 4:2:0 frames go into a yuv420p encoder without conversion.
// Colour: RGB <-> YUV conversions use BT.601 limited range, the convention of
// stfx's YUV frames (sampling/colour.h), and YUV streams are tagged so.
// Alpha is not stored.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

extern "C" {
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
}

#include "core/atomic_output.h"
#include "io/ffmpeg_util.h"
#include "io/readers_writers.h"

namespace stfx::io {

namespace {

using namespace ffmpeg;  // NOLINT(google-build-using-namespace): internal helpers

struct OutputDeleter {
  void operator()(AVFormatContext* c) const {
    if (c->pb != nullptr && (c->oformat->flags & AVFMT_NOFILE) == 0) avio_closep(&c->pb);
    avformat_free_context(c);
  }
};
using OutputPtr = std::unique_ptr<AVFormatContext, OutputDeleter>;

// 29.97 -> 30000/1001, 25 -> 25/1, 12.5 -> 25/2.
AVRational frame_rate_of(double fps) {
  const double rounded = std::round(fps);
  if (std::fabs(fps - rounded) < 1e-6) return AVRational{static_cast<int>(rounded), 1};
  const double ntsc = std::round(fps * 1.001);
  if (std::fabs(fps - ntsc * 1000.0 / 1001.0) < 1e-3) return AVRational{static_cast<int>(ntsc) * 1000, 1001};
  return av_d2q(fps, 1000000);
}

AVPixelFormat source_format(ColourModel model) {
  switch (model) {
    case ColourModel::Grey:
      return AV_PIX_FMT_GRAY8;
    case ColourModel::GreyAlpha:
      return AV_PIX_FMT_YA8;
    case ColourModel::Rgb:
      return AV_PIX_FMT_RGB24;
    case ColourModel::Rgba:
      return AV_PIX_FMT_RGBA;
    case ColourModel::Yuv420:
      return AV_PIX_FMT_YUV420P;
  }
  return AV_PIX_FMT_NONE;
}

bool supports(const AVCodec* codec, AVPixelFormat format) {
  if (codec->pix_fmts == nullptr) return false;
  for (const AVPixelFormat* p = codec->pix_fmts; *p != AV_PIX_FMT_NONE; ++p) {
    if (*p == format) return true;
  }
  return false;
}

// Whether the container can hold the codec (unknown counts as yes).
bool container_takes(const AVOutputFormat* container, const AVCodec* codec) {
  return avformat_query_codec(container, codec->id, FF_COMPLIANCE_NORMAL) != 0;
}

std::string extension_of(const std::string& path) {
  return std::filesystem::path(path).extension().string();
}

// The encoders of each codec family, best first.
std::vector<const char*> encoders_of(const std::string& family) {
  if (family == "h264") return {"libx264"};
  if (family == "hevc") return {"libx265"};
  if (family == "vp9") return {"libvpx-vp9"};
  if (family == "av1") return {"libsvtav1", "libaom-av1", "librav1e"};
  if (family == "prores") return {"prores_ks", "prores"};
  if (family == "ffv1") return {"ffv1"};
  return {};
}

bool is_webm(const AVOutputFormat* container) {
  return std::string(container->name).find("webm") != std::string::npos;
}

Result<const AVCodec*> choose_codec(const std::string& path, const AVOutputFormat* container,
                                    const std::string& requested) {
  if (!requested.empty()) {
    std::vector<const char*> names = encoders_of(requested);
    const bool family = !names.empty();
    if (!family) names = {requested.c_str()};
    for (const char* name : names) {
      const AVCodec* codec = avcodec_find_encoder_by_name(name);
      if (codec == nullptr || codec->type != AVMEDIA_TYPE_VIDEO) continue;
      if (!container_takes(container, codec)) {
        std::string why = path + ": a " + extension_of(path) + " file cannot hold " + requested + " video";
        why += is_webm(container) ? " (webm holds vp9 or av1)" : " (try .mkv)";
        return bad_input(why);
      }
      return codec;
    }
    if (family) {
      return bad_input(path + ": this FFmpeg has no " + requested + " encoder (looked for " + names.front() +
                       (names.size() > 1 ? " and others" : "") + ")");
    }
    return bad_input(path + ": FFmpeg has no video encoder '" + requested +
                     "' (codecs: h264, hevc, vp9, av1, prores, ffv1, or an encoder of ffmpeg -encoders)");
  }
  // The container's usual codec first: VP9 (then AV1) for WebM, H.264 for the
  // rest; then a lossless one it holds.
  std::vector<const char*> names;
  if (is_webm(container)) {
    names = {"libvpx-vp9", "libsvtav1", "libaom-av1", "librav1e"};
  } else {
    names = {"libx264", "ffv1", "png"};
  }
  std::string tried;
  for (const char* name : names) {
    const AVCodec* codec = avcodec_find_encoder_by_name(name);
    if (codec != nullptr && container_takes(container, codec)) return codec;
    tried += std::string(tried.empty() ? "" : ", ") + name;
  }
  return bad_input(path + ": no encoder for a " + extension_of(path) + " file in this FFmpeg (tried " + tried +
                   "); write .mkv instead");
}

// CRF (and speed) per encoder: `crf` < 0 takes the defaults below, which
// keep the picture visually lossless at sane speed.
Result<void> set_quality(AVCodecContext* enc, const std::string& name, AVPixelFormat pixel_format, int crf) {
  const auto set = [&](const char* key, const std::string& value) {
    av_opt_set(enc->priv_data, key, value.c_str(), 0);
  };
  const auto check = [&](int low, int high) -> Result<void> {
    if (crf >= 0 && (crf < low || crf > high)) {
      return bad_input("--crf " + std::to_string(crf) + ": " + name + " takes " + std::to_string(low) + ".." +
                       std::to_string(high));
    }
    return {};
  };
  if (name == "libx264" || name == "libx265") {
    STFX_TRY(check(0, 51));
    set("crf", std::to_string(crf >= 0 ? crf : 18));
    set("preset", "medium");
    if (name == "libx264" && pixel_format == AV_PIX_FMT_YUV444P) set("profile", "high444");
    if (name == "libx265") set("x265-params", "log-level=error");
  } else if (name == "libvpx-vp9") {
    STFX_TRY(check(0, 63));
    set("crf", std::to_string(crf >= 0 ? crf : 31));
    enc->bit_rate = 0;  // constant quality
    set("row-mt", "1");
    set("deadline", "good");
    set("cpu-used", "4");
  } else if (name == "libsvtav1" || name == "libaom-av1") {
    STFX_TRY(check(0, 63));
    set("crf", std::to_string(crf >= 0 ? crf : 30));
    if (name == "libsvtav1") set("preset", "8");
    if (name == "libaom-av1") set("cpu-used", "6");
  } else if (name == "librav1e") {
    STFX_TRY(check(0, 255));
    set("qp", std::to_string(crf >= 0 ? crf : 80));
    set("speed", "8");
  } else if (crf >= 0 && name != "ffv1" && name.rfind("prores", 0) != 0) {
    return bad_input("--crf: the " + name + " encoder takes no CRF");
  }
  return {};
}

AVPixelFormat choose_pixel_format(const AVCodec* codec, const FrameFormat& format) {
  const AVPixelFormat source = source_format(format.model);
  const std::string name = codec->name;
  const bool even = format.width % 2 == 0 && format.height % 2 == 0;
  if (name == "libx264" || name == "libx265" || name == "libvpx-vp9" || name == "libaom-av1") {
    return even ? AV_PIX_FMT_YUV420P : AV_PIX_FMT_YUV444P;
  }
  if (name == "libsvtav1" || name == "librav1e") return AV_PIX_FMT_YUV420P;  // 4:2:0 only (odd sizes: refused)
  if (name == "prores_ks" || name == "prores") return AV_PIX_FMT_YUV422P10LE;
  if (codec->pix_fmts == nullptr || supports(codec, source)) return source;
  return avcodec_find_best_pix_fmt_of_list(codec->pix_fmts, source, 0, nullptr);
}

class VideoWriter final : public FrameWriter {
 public:
  static Result<std::unique_ptr<FrameWriter>> open(const std::string& path, const FrameFormat& format,
                                                   const OutputOptions& options) {
    std::unique_ptr<VideoWriter> writer(new VideoWriter(path, format));
    STFX_TRY(writer->init(options));
    return std::unique_ptr<FrameWriter>(std::move(writer));
  }

  [[nodiscard]] const FrameFormat& format() const override { return format_; }

  Result<void> write(const Frame& frame) override {
    if (finished_) return internal_error(path_ + ": write() after finish()");
    STFX_TRY(io::check_frame_format(path_, format_, frame.format));
    const std::string where = path_ + ": frame " + std::to_string(next_pts_) + ": ";
    // The encoder may still hold the previous frame; then this gives a new buffer.
    int ret = av_frame_make_writable(encoded_.get());
    if (ret < 0) return internal_error(where + "cannot allocate (" + error_text(ret) + ")");
    AVFrame* target = direct_ ? encoded_.get() : staging_.get();
    for (int p = 0; p < format_.plane_count(); ++p) {
      const Image& plane = frame.planes[static_cast<std::size_t>(p)];
      const auto row_bytes = static_cast<int>(plane.layout.row_bytes());
      av_image_copy_plane(target->data[p], target->linesize[p], plane.pixels.data(), row_bytes, row_bytes,
                          plane.layout.height);
    }
    if (!direct_) {
      const int rows = sws_scale(sws_.get(), staging_->data, staging_->linesize, 0, format_.height, encoded_->data,
                                 encoded_->linesize);
      if (rows != format_.height) return internal_error(where + "pixel format conversion failed");
    }
    encoded_->pts = next_pts_++;
    ret = avcodec_send_frame(encoder_.get(), encoded_.get());
    if (ret < 0) return internal_error(where + "cannot encode (" + error_text(ret) + ")");
    return drain(where);
  }

  Result<void> finish() override {
    if (finished_) return committed_ ? Result<void>{} : internal_error(path_ + ": finishing failed before");
    finished_ = true;
    const std::string where = path_ + ": ";
    int ret = avcodec_send_frame(encoder_.get(), nullptr);
    if (ret < 0 && ret != kEof) return internal_error(where + "cannot flush the encoder (" + error_text(ret) + ")");
    STFX_TRY(drain(where));
    ret = av_write_trailer(output_.get());
    if (ret < 0) return io_error(where + "cannot finish the file (" + error_text(ret) + ")");
    if (output_->pb != nullptr && (output_->oformat->flags & AVFMT_NOFILE) == 0) {
      // avio buffers: a write that failed (a full disk) is only recorded in
      // pb->error, which avio_closep() does not return.
      avio_flush(output_->pb);
      if (output_->pb->error < 0) return io_error(where + "cannot write (" + error_text(output_->pb->error) + ")");
      ret = avio_closep(&output_->pb);
      if (ret < 0) return io_error(where + "cannot close the file (" + error_text(ret) + ")");
    }
    STFX_TRY(outputs_.commit());
    committed_ = true;
    return {};
  }

 private:
  VideoWriter(std::string path, const FrameFormat& format) : path_(std::move(path)), format_(format) {}

  Result<void> init(const OutputOptions& options) {
    if (format_.model != ColourModel::Grey && format_.model != ColourModel::GreyAlpha &&
        format_.model != ColourModel::Rgb && format_.model != ColourModel::Rgba &&
        format_.model != ColourModel::Yuv420) {
      return bad_input(path_ + ": video takes grey, RGB, RGBA or YUV 4:2:0 frames");
    }
    STFX_TRY(validate_frame_size(path_, format_.width, format_.height));
    if (!std::isfinite(options.fps) || options.fps <= 0.0 || options.fps > 1000.0) {
      return bad_input(path_ + ": frame rate " + std::to_string(options.fps) + " is outside (0, 1000]");
    }
    STFX_TRY(check_may_write(path_, options.force));

    AVFormatContext* raw = nullptr;
    int ret = avformat_alloc_output_context2(&raw, nullptr, nullptr, path_.c_str());
    if (ret < 0 || raw == nullptr) {
      return bad_input(path_ + ": FFmpeg knows no container for '" + extension_of(path_) + "'");
    }
    output_.reset(raw);
    auto codec = choose_codec(path_, output_->oformat, options.video_codec);
    if (!codec) return codec.error();
    const AVPixelFormat pixel_format = choose_pixel_format(*codec, format_);
    if (pixel_format == AV_PIX_FMT_NONE)
      return bad_input(path_ + ": " + (*codec)->name + " takes no usable pixel format");

    encoder_.reset(avcodec_alloc_context3(*codec));
    packet_.reset(av_packet_alloc());
    encoded_.reset(av_frame_alloc());
    if (!encoder_ || !packet_ || !encoded_) return internal_error(path_ + ": out of memory");
    const AVRational rate = frame_rate_of(options.fps);
    AVCodecContext* enc = encoder_.get();
    enc->width = format_.width;
    enc->height = format_.height;
    enc->pix_fmt = pixel_format;
    enc->time_base = av_inv_q(rate);
    enc->framerate = rate;
    enc->sample_aspect_ratio = AVRational{1, 1};
    enc->thread_count = 0;
    if (is_yuv(pixel_format)) {
      enc->colorspace = AVCOL_SPC_SMPTE170M;
      enc->color_range = AVCOL_RANGE_MPEG;
      enc->color_primaries = AVCOL_PRI_SMPTE170M;
      enc->color_trc = AVCOL_TRC_SMPTE170M;
    }
    if ((output_->oformat->flags & AVFMT_GLOBALHEADER) != 0) enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    STFX_TRY(set_quality(enc, (*codec)->name, pixel_format, options.crf));
    ret = avcodec_open2(enc, *codec, nullptr);
    if (ret < 0) {
      return bad_input(path_ + ": cannot open the " + (*codec)->name + " encoder for " + std::to_string(format_.width) +
                       "x" + std::to_string(format_.height) + " " + av_get_pix_fmt_name(pixel_format) + " (" +
                       error_text(ret) + ")");
    }

    stream_ = avformat_new_stream(output_.get(), nullptr);
    if (stream_ == nullptr) return internal_error(path_ + ": out of memory");
    stream_->time_base = enc->time_base;
    stream_->avg_frame_rate = rate;
    stream_->r_frame_rate = rate;
    ret = avcodec_parameters_from_context(stream_->codecpar, enc);
    if (ret < 0) return internal_error(path_ + ": cannot set the stream parameters (" + error_text(ret) + ")");

    STFX_TRY(allocate_frames(pixel_format));

    // The container follows the final name; the bytes go to the temporary one.
    const std::string temp = outputs_.add(path_);
    av_freep(&output_->url);
    output_->url = av_strdup(temp.c_str());
    if ((output_->oformat->flags & AVFMT_NOFILE) == 0) {
      const std::string url = "file:" + temp;
      ret = avio_open(&output_->pb, url.c_str(), AVIO_FLAG_WRITE);
      if (ret < 0) return io_error(path_ + ": cannot create " + temp + " (" + error_text(ret) + ")");
    }
    ret = avformat_write_header(output_.get(), nullptr);
    if (ret < 0) return bad_input(path_ + ": cannot start the file (" + error_text(ret) + ")");
    return {};
  }

  Result<void> allocate_frames(AVPixelFormat pixel_format) {
    const AVPixelFormat source = source_format(format_.model);
    direct_ = source == pixel_format;
    encoded_->format = pixel_format;
    encoded_->width = format_.width;
    encoded_->height = format_.height;
    encoded_->color_range = encoder_->color_range;
    encoded_->colorspace = encoder_->colorspace;
    int ret = av_frame_get_buffer(encoded_.get(), 0);
    if (ret < 0) return internal_error(path_ + ": cannot allocate a frame (" + error_text(ret) + ")");
    if (direct_) return {};
    // A padded copy of each input frame, so swscale never reads past the Frame's rows.
    staging_.reset(av_frame_alloc());
    if (!staging_) return internal_error(path_ + ": out of memory");
    staging_->format = source;
    staging_->width = format_.width;
    staging_->height = format_.height;
    ret = av_frame_get_buffer(staging_.get(), 0);
    if (ret < 0) return internal_error(path_ + ": cannot allocate a frame (" + error_text(ret) + ")");
    sws_.reset(sws_getContext(format_.width, format_.height, source, format_.width, format_.height, pixel_format,
                              kSwsFlags, nullptr, nullptr, nullptr));
    if (!sws_) {
      return bad_input(path_ + ": cannot convert " + to_string(format_.model) + " frames to " +
                       av_get_pix_fmt_name(pixel_format));
    }
    const int* bt601 = sws_getCoefficients(SWS_CS_ITU601);
    if (is_yuv(pixel_format) && !is_yuv(source)) {
      sws_setColorspaceDetails(sws_.get(), bt601, 1, bt601, 0, 0, 1 << 16, 1 << 16);  // full RGB -> limited YUV
    } else if (is_yuv(source) && !is_yuv(pixel_format)) {
      sws_setColorspaceDetails(sws_.get(), bt601, 0, bt601, 1, 0, 1 << 16, 1 << 16);  // limited YUV -> full RGB
    }
    return {};
  }

  // Writes every packet the encoder has ready.
  Result<void> drain(const std::string& where) {
    while (true) {
      int ret = avcodec_receive_packet(encoder_.get(), packet_.get());
      if (ret == kAgain || ret == kEof) return {};
      if (ret < 0) return internal_error(where + "cannot encode (" + error_text(ret) + ")");
      av_packet_rescale_ts(packet_.get(), encoder_->time_base, stream_->time_base);
      packet_->stream_index = stream_->index;
      ret = av_interleaved_write_frame(output_.get(), packet_.get());
      if (ret < 0) return io_error(where + "cannot write (" + error_text(ret) + ")");
    }
  }

  AtomicOutputs outputs_;  // first member: removes the temporary after the file is closed
  std::string path_;
  FrameFormat format_;
  OutputPtr output_;
  AVStream* stream_ = nullptr;  // owned by output_
  CodecPtr encoder_;
  PacketPtr packet_;
  FramePtr encoded_;  // the encoder's input
  FramePtr staging_;  // padded copy of the Frame for swscale (not used on the direct path)
  SwsPtr sws_;
  bool direct_ = false;  // Frame planes copied straight into the encoder frame
  std::int64_t next_pts_ = 0;
  bool finished_ = false;
  bool committed_ = false;
};

}  // namespace

Result<std::unique_ptr<FrameWriter>> open_video_writer(const std::string& path, const FrameFormat& format,
                                                       const OutputOptions& options) {
  ffmpeg::quiet_logs();
  return VideoWriter::open(path, format, options);
}

}  // namespace stfx::io
