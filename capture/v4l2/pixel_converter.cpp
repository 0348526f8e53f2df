#include "v4l2/pixel_converter.h"

#include <linux/videodev2.h>
#include <turbojpeg.h>

#include <array>
#include <cstring>
#include <utility>

#include "io/ffmpeg_util.h"

namespace stfx::capture {

namespace {

struct Named {
  PixelCode code;
  std::uint32_t fourcc;
  const char* name;
};

constexpr std::array<Named, 6> kCodes{{
    {PixelCode::Yuyv, V4L2_PIX_FMT_YUYV, "yuyv"},
    {PixelCode::Nv12, V4L2_PIX_FMT_NV12, "nv12"},
    {PixelCode::Mjpeg, V4L2_PIX_FMT_MJPEG, "mjpeg"},
    {PixelCode::Rgb24, V4L2_PIX_FMT_RGB24, "rgb24"},
    {PixelCode::Bgr24, V4L2_PIX_FMT_BGR24, "bgr24"},
    {PixelCode::Grey, V4L2_PIX_FMT_GREY, "grey"},
}};

AVPixelFormat av_format_of(PixelCode code) {
  switch (code) {
    case PixelCode::Yuyv:
      return AV_PIX_FMT_YUYV422;
    case PixelCode::Nv12:
      return AV_PIX_FMT_NV12;
    case PixelCode::Rgb24:
      return AV_PIX_FMT_RGB24;
    case PixelCode::Bgr24:
      return AV_PIX_FMT_BGR24;
    case PixelCode::Grey:
      return AV_PIX_FMT_GRAY8;
    case PixelCode::Mjpeg:
      break;
  }
  return AV_PIX_FMT_NONE;
}

std::uint32_t packed_bytes_per_line(PixelCode code, int width) {
  const auto w = static_cast<std::uint32_t>(width);
  switch (code) {
    case PixelCode::Yuyv:
      return w * 2;
    case PixelCode::Rgb24:
    case PixelCode::Bgr24:
      return w * 3;
    case PixelCode::Nv12:
    case PixelCode::Grey:
      return w;
    case PixelCode::Mjpeg:
      break;
  }
  return 0;
}

}  // namespace

std::uint32_t v4l2_fourcc_of(PixelCode code) {
  for (const Named& named : kCodes) {
    if (named.code == code) return named.fourcc;
  }
  return 0;
}

std::optional<PixelCode> pixel_code_of_v4l2(std::uint32_t fourcc) {
  for (const Named& named : kCodes) {
    if (named.fourcc == fourcc) return named.code;
  }
  // Some UVC cameras call their MJPEG "JPEG".
  if (fourcc == V4L2_PIX_FMT_JPEG) return PixelCode::Mjpeg;
  return std::nullopt;
}

const char* pixel_code_name(PixelCode code) {
  for (const Named& named : kCodes) {
    if (named.code == code) return named.name;
  }
  return "?";
}

std::optional<PixelCode> pixel_code_named(const std::string& name) {
  for (const Named& named : kCodes) {
    if (name == named.name) return named.code;
  }
  if (name == "gray") return PixelCode::Grey;
  if (name == "jpeg") return PixelCode::Mjpeg;
  return std::nullopt;
}

std::string fourcc_text(std::uint32_t fourcc) {
  std::string text;
  for (int k = 0; k < 4; ++k) {
    const auto c = static_cast<char>((fourcc >> (8 * k)) & 0xffU);
    text += (c >= ' ' && c <= '~') ? c : '.';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

struct PixelConverter::State {
  PixelLayout in;
  std::string what;
  io::ffmpeg::SwsPtr sws;   // raw formats: convert + scale in one pass
  tjhandle jpeg = nullptr;  // MJPEG
  Frame decoded;            // MJPEG at its own size, when that is not the output's
  std::optional<FrameScaler> jpeg_scaler;
  int scaler_width = 0;
  int scaler_height = 0;

  State() = default;
  State(const State&) = delete;
  State& operator=(const State&) = delete;
  ~State() {
    if (jpeg != nullptr) tjDestroy(jpeg);
  }
};

PixelConverter::PixelConverter(std::unique_ptr<State> state) : state_(std::move(state)) {}
PixelConverter::PixelConverter(PixelConverter&&) noexcept = default;
PixelConverter& PixelConverter::operator=(PixelConverter&&) noexcept = default;
PixelConverter::~PixelConverter() = default;

Result<PixelConverter> PixelConverter::create(const PixelLayout& in, int out_width, int out_height,
                                              const std::string& what) {
  if (in.width < 1 || in.height < 1 || out_width < 1 || out_height < 1) {
    return internal_error(what + ": frame size " + std::to_string(in.width) + "x" + std::to_string(in.height) +
                          " cannot be converted");
  }
  auto state = std::make_unique<State>();
  state->in = in;
  state->what = what;
  std::size_t frame_bytes = 0;
  if (in.code == PixelCode::Mjpeg) {
    state->jpeg = tjInitDecompress();
    if (state->jpeg == nullptr)
      return internal_error(what + ": cannot start the JPEG decoder: " + tjGetErrorStr2(nullptr));
  } else {
    const std::uint32_t packed = packed_bytes_per_line(in.code, in.width);
    if (state->in.bytes_per_line == 0) state->in.bytes_per_line = packed;
    if (state->in.bytes_per_line < packed) {
      return internal_error(what + ": " + std::to_string(state->in.bytes_per_line) + " bytes per line is less than a " +
                            std::to_string(in.width) + "-pixel " + pixel_code_name(in.code) + " row");
    }
    const std::size_t rows = static_cast<std::size_t>(in.height);
    frame_bytes = static_cast<std::size_t>(state->in.bytes_per_line) * rows;
    if (in.code == PixelCode::Nv12) {
      if (in.width % 2 != 0 || in.height % 2 != 0) return internal_error(what + ": NV12 needs an even frame size");
      frame_bytes += static_cast<std::size_t>(state->in.bytes_per_line) * (rows / 2);
    }
    if (in.code == PixelCode::Yuyv && in.width % 2 != 0) return internal_error(what + ": YUYV needs an even width");
    io::ffmpeg::quiet_logs();
    SwsContext* context = sws_getContext(in.width, in.height, av_format_of(in.code), out_width, out_height,
                                         AV_PIX_FMT_RGB24, SWS_BILINEAR, nullptr, nullptr, nullptr);
    if (context == nullptr) {
      return internal_error(what + ": libswscale cannot convert " + pixel_code_name(in.code) + " " +
                            std::to_string(in.width) + "x" + std::to_string(in.height) + " to RGB " +
                            std::to_string(out_width) + "x" + std::to_string(out_height));
    }
    state->sws.reset(context);
  }
  PixelConverter converter(std::move(state));
  converter.out_ = FrameFormat{out_width, out_height, ColourModel::Rgb};
  converter.frame_bytes_ = frame_bytes;
  return converter;
}

bool PixelConverter::convert(const std::uint8_t* data, std::size_t bytes, Frame& out, std::string& why) {
  State& s = *state_;
  out.allocate(out_);
  std::uint8_t* target = out.planes[0].pixels.data();
  const int target_stride = static_cast<int>(out.planes[0].layout.row_bytes());
  if (s.in.code != PixelCode::Mjpeg) {
    if (bytes < frame_bytes_) {
      why = "a " + std::string(pixel_code_name(s.in.code)) + " buffer of " + std::to_string(bytes) +
            " bytes, a frame needs " + std::to_string(frame_bytes_);
      return false;
    }
    const int stride = static_cast<int>(s.in.bytes_per_line);
    const bool same_size = s.in.width == out_.width && s.in.height == out_.height;
    if (s.in.code == PixelCode::Rgb24 && same_size) {
      // Already what the runtime wants: a copy, row by row when padded.
      const std::size_t row = out.planes[0].layout.row_bytes();
      if (static_cast<std::size_t>(stride) == row) {
        std::memcpy(target, data, row * static_cast<std::size_t>(out_.height));
      } else {
        for (int y = 0; y < out_.height; ++y) {
          std::memcpy(target + static_cast<std::size_t>(y) * row, data + static_cast<std::size_t>(y) * stride, row);
        }
      }
      return true;
    }
    const std::array<const std::uint8_t*, 4> source{
        data, s.in.code == PixelCode::Nv12 ? data + static_cast<std::size_t>(stride) * s.in.height : nullptr, nullptr,
        nullptr};
    const std::array<int, 4> source_stride{stride, s.in.code == PixelCode::Nv12 ? stride : 0, 0, 0};
    const std::array<std::uint8_t*, 4> destination{target, nullptr, nullptr, nullptr};
    const std::array<int, 4> destination_stride{target_stride, 0, 0, 0};
    sws_scale(s.sws.get(), source.data(), source_stride.data(), 0, s.in.height, destination.data(),
              destination_stride.data());
    return true;
  }

  // MJPEG. The header says the real size (a camera may send another than it
  // negotiated, and a truncated buffer fails here rather than in the decoder).
  if (bytes < 4 || data[0] != 0xff || data[1] != 0xd8) {
    why = "an MJPEG buffer of " + std::to_string(bytes) + " bytes that is not a JPEG";
    return false;
  }
  int width = 0;
  int height = 0;
  int subsampling = 0;
  int colourspace = 0;
  auto* jpeg_data = const_cast<unsigned char*>(data);  // NOLINT: turbojpeg 2.1 takes non-const but does not write
  if (tjDecompressHeader3(s.jpeg, jpeg_data, static_cast<unsigned long>(bytes), &width, &height, &subsampling,
                          &colourspace) != 0) {
    why = std::string("a JPEG header that does not decode: ") + tjGetErrorStr2(s.jpeg);
    return false;
  }
  const bool direct = width == out_.width && height == out_.height;
  std::uint8_t* decode_into = target;
  int decode_pitch = target_stride;
  if (!direct) {
    const FrameFormat native{width, height, ColourModel::Rgb};
    s.decoded.allocate(native);  // reused: reallocated only if the camera changes its size
    if (!s.jpeg_scaler || s.scaler_width != width || s.scaler_height != height) {
      auto scaler = FrameScaler::create(native, out_, s.what);
      if (!scaler) {
        why = scaler.error().message;
        return false;
      }
      s.jpeg_scaler.emplace(std::move(*scaler));
      s.scaler_width = width;
      s.scaler_height = height;
    }
    decode_into = s.decoded.planes[0].pixels.data();
    decode_pitch = static_cast<int>(s.decoded.planes[0].layout.row_bytes());
  }
  if (tjDecompress2(s.jpeg, jpeg_data, static_cast<unsigned long>(bytes), decode_into, width, decode_pitch, height,
                    TJPF_RGB, 0) != 0 &&
      tjGetErrorCode(s.jpeg) != TJERR_WARNING) {
    // A warning (corrupt data the decoder got past) still gives a picture.
    why = std::string("a JPEG that does not decode: ") + tjGetErrorStr2(s.jpeg);
    return false;
  }
  if (!direct) s.jpeg_scaler->scale(s.decoded, out);
  return true;
}

}  // namespace stfx::capture
