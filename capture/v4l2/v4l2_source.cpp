#include "v4l2/v4l2_source.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <utility>

#include "spec_params.h"

namespace stfx::capture {

namespace {

using v4l2::DeviceLayer;
using v4l2::errno_text;

// Formats tried when the spec names none, in this order: no conversion,
// cheap conversions, the decoder, and grey last (it loses the colour).
constexpr std::array<PixelCode, 6> kPreference{PixelCode::Rgb24, PixelCode::Yuyv,  PixelCode::Nv12,
                                               PixelCode::Bgr24, PixelCode::Mjpeg, PixelCode::Grey};

bool gone_errno(int error) {
  return error == ENODEV || error == ENXIO || error == ENOENT || error == EBADF || error == EPIPE;
}

std::string size_text(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

std::string format_text(std::uint32_t fourcc, int width, int height, double fps) {
  std::string text = fourcc_text(fourcc) + " " + size_text(width, height);
  if (fps > 0) text += " at " + rate_text(fps) + " fps";
  return text;
}

double fps_of(const v4l2_fract& interval) {
  if (interval.numerator == 0 || interval.denominator == 0) return 0;
  return static_cast<double>(interval.denominator) / interval.numerator;
}

// Rounded to 1/1000 fps: what S_PARM takes.
v4l2_fract interval_of(double fps) {
  v4l2_fract fract{};
  fract.numerator = 1000;
  fract.denominator = static_cast<std::uint32_t>(std::lround(fps * 1000));
  return fract;
}

class V4l2Source final : public LiveSource, public DmabufSource {
 public:
  V4l2Source(std::shared_ptr<DeviceLayer> layer, std::string path, Clock& clock)
      : layer_(std::move(layer)), path_(std::move(path)), clock_(clock) {}
  V4l2Source(const V4l2Source&) = delete;
  V4l2Source& operator=(const V4l2Source&) = delete;
  ~V4l2Source() override { shutdown(); }

  // The whole negotiation; on failure the destructor undoes what was done.
  Result<void> start(const V4l2Options& options, const SourceOpenOptions& open_options, bool& absent,
                     std::string& negotiation, bool& adjusted);

  [[nodiscard]] const SourceInfo& info() const override { return info_; }
  ReadStatus read(Frame& frame, double& timestamp, double timeout, std::string& why) override;
  bool enable_dmabuf(std::string& why) override;
  [[nodiscard]] const DmabufFrame* current_dmabuf() const override { return held_ >= 0 ? &current_ : nullptr; }

 protected:
  [[nodiscard]] double now() const override { return clock_.now(); }

 private:
  struct Mapped {
    void* address = nullptr;
    std::size_t length = 0;
    int dmabuf = -1;
    std::uint64_t dmabuf_id = 0;  // DmabufFrame::buffer_id of its export
  };

  std::string what() const { return "v4l2:" + path_; }
  Error failure(const std::string& call, int error, bool& absent) {
    absent = gone_errno(error);
    return internal_error(what() + ": " + call + ": " + errno_text(error));
  }
  int xioctl(unsigned long request, void* argument) { return layer_->ioctl(fd_, request, argument); }
  bool queue(std::uint32_t index) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    buffer.index = index;
    return xioctl(VIDIOC_QBUF, &buffer) == 0;
  }
  std::vector<std::uint32_t> enumerate_formats();
  bool offers_size(std::uint32_t fourcc, int width, int height);
  bool offers_rate(std::uint32_t fourcc, int width, int height, double fps);
  void shutdown();

  std::shared_ptr<DeviceLayer> layer_;
  std::string path_;
  Clock& clock_;
  int fd_ = -1;
  bool streaming_ = false;
  std::vector<Mapped> buffers_;
  std::optional<PixelConverter> converter_;
  PixelCode code_ = PixelCode::Yuyv;
  int width_ = 0;
  int height_ = 0;
  std::uint32_t bytes_per_line_ = 0;
  SourceInfo info_;
  std::optional<double> first_timestamp_;
  double last_timestamp_ = -1;
  bool dmabuf_ = false;
  int held_ = -1;  // the buffer behind the last frame, kept dequeued for the DMABUF importer
  DmabufFrame current_;
  std::uint64_t bad_frames_ = 0;
};

std::vector<std::uint32_t> V4l2Source::enumerate_formats() {
  std::vector<std::uint32_t> formats;
  for (std::uint32_t index = 0; index < 64; ++index) {
    v4l2_fmtdesc desc{};
    desc.index = index;
    desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(VIDIOC_ENUM_FMT, &desc) != 0) break;
    formats.push_back(desc.pixelformat);
  }
  return formats;
}

bool V4l2Source::offers_size(std::uint32_t fourcc, int width, int height) {
  for (std::uint32_t index = 0; index < 256; ++index) {
    v4l2_frmsizeenum sizes{};
    sizes.index = index;
    sizes.pixel_format = fourcc;
    if (xioctl(VIDIOC_ENUM_FRAMESIZES, &sizes) != 0) return index == 0;  // the driver does not say: maybe
    if (sizes.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
      if (static_cast<int>(sizes.discrete.width) == width && static_cast<int>(sizes.discrete.height) == height)
        return true;
    } else {
      const auto& s = sizes.stepwise;
      const auto w = static_cast<std::uint32_t>(width);
      const auto h = static_cast<std::uint32_t>(height);
      return w >= s.min_width && w <= s.max_width && h >= s.min_height && h <= s.max_height &&
             (s.step_width == 0 || (w - s.min_width) % s.step_width == 0) &&
             (s.step_height == 0 || (h - s.min_height) % s.step_height == 0);
    }
  }
  return false;
}

bool V4l2Source::offers_rate(std::uint32_t fourcc, int width, int height, double fps) {
  for (std::uint32_t index = 0; index < 64; ++index) {
    v4l2_frmivalenum interval{};
    interval.index = index;
    interval.pixel_format = fourcc;
    interval.width = static_cast<std::uint32_t>(width);
    interval.height = static_cast<std::uint32_t>(height);
    if (xioctl(VIDIOC_ENUM_FRAMEINTERVALS, &interval) != 0) return index == 0;
    if (interval.type == V4L2_FRMIVAL_TYPE_DISCRETE) {
      if (fps_of(interval.discrete) >= fps - 0.01) return true;
    } else {
      return fps_of(interval.stepwise.min) >= fps - 0.01;  // the shortest interval is the highest rate
    }
  }
  return false;
}

Result<void> V4l2Source::start(const V4l2Options& options, const SourceOpenOptions& open_options, bool& absent,
                               std::string& negotiation, bool& adjusted) {
  absent = false;
  adjusted = false;
  fd_ = layer_->open(path_, O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    const int error = errno;
    absent = error == ENOENT || error == ENODEV || error == ENXIO;
    std::string hint;
    if (error == EACCES || error == EPERM) hint = " (is the user in the 'video' group?)";
    if (error == EBUSY) hint = " (another program has it open?)";
    return internal_error(what() + ": cannot open: " + errno_text(error) + hint);
  }

  v4l2_capability caps{};
  if (xioctl(VIDIOC_QUERYCAP, &caps) != 0) return failure("VIDIOC_QUERYCAP", errno, absent);
  const std::uint32_t device_caps =
      (caps.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? caps.device_caps : caps.capabilities;
  const std::string card(reinterpret_cast<const char*>(caps.card),  // NOLINT: the kernel's u8 array of text
                         strnlen(reinterpret_cast<const char*>(caps.card), sizeof caps.card));
  if ((device_caps & V4L2_CAP_VIDEO_CAPTURE) == 0) {
    if ((device_caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) != 0)
      return bad_input(what() + ": \"" + card + "\" is a multi-planar capture device, which v4l2: does not take");
    if ((device_caps & V4L2_CAP_META_CAPTURE) != 0)
      return bad_input(what() + ": a metadata node of \"" + card + "\", not its picture (try the node before it)");
    return bad_input(what() + ": \"" + card + "\" is not a video capture device");
  }
  if ((device_caps & V4L2_CAP_STREAMING) == 0)
    return bad_input(what() + ": \"" + card + "\" cannot stream (no V4L2_CAP_STREAMING)");

  // ---- the format -----------------------------------------------------
  const std::vector<std::uint32_t> offered = enumerate_formats();
  if (offered.empty()) {
    if (errno == ENODEV) return failure("VIDIOC_ENUM_FMT", errno, absent);
    return bad_input(what() + ": \"" + card + "\" lists no pixel formats");
  }
  auto offered_text = [&] {
    std::string text;
    for (const std::uint32_t fourcc : offered) text += (text.empty() ? "" : ", ") + fourcc_text(fourcc);
    return text;
  };
  v4l2_format format{};
  format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(VIDIOC_G_FMT, &format) != 0) return failure("VIDIOC_G_FMT", errno, absent);
  const int asked_width = options.size ? options.size->width : static_cast<int>(format.fmt.pix.width);
  const int asked_height = options.size ? options.size->height : static_cast<int>(format.fmt.pix.height);
  std::uint32_t asked_fourcc = 0;
  if (options.format) {
    asked_fourcc = v4l2_fourcc_of(*options.format);
    const bool there = std::find(offered.begin(), offered.end(), asked_fourcc) != offered.end() ||
                       (*options.format == PixelCode::Mjpeg &&
                        std::find(offered.begin(), offered.end(), V4L2_PIX_FMT_JPEG) != offered.end());
    if (!there) {
      return bad_input(what() + ": invalid: \"" + card + "\" does not offer " + fourcc_text(asked_fourcc) +
                       " (it offers " + offered_text() + ")");
    }
    if (std::find(offered.begin(), offered.end(), asked_fourcc) == offered.end()) asked_fourcc = V4L2_PIX_FMT_JPEG;
  } else {
    // The first preferred format at the size and rate, else the first at the
    // size, else the first the source can convert at all.
    std::uint32_t at_size = 0;
    std::uint32_t any = 0;
    for (const PixelCode code : kPreference) {
      for (const std::uint32_t fourcc : offered) {
        if (pixel_code_of_v4l2(fourcc) != code) continue;
        if (any == 0) any = fourcc;
        if (!offers_size(fourcc, asked_width, asked_height)) continue;
        if (at_size == 0) at_size = fourcc;
        if (asked_fourcc == 0 && (!options.fps || offers_rate(fourcc, asked_width, asked_height, *options.fps)))
          asked_fourcc = fourcc;
      }
    }
    if (asked_fourcc == 0) asked_fourcc = at_size != 0 ? at_size : any;
    if (asked_fourcc == 0) {
      return bad_input(what() + ": invalid: \"" + card + "\" offers none of the formats v4l2: takes (it offers " +
                       offered_text() + "; v4l2: takes YUYV, NV12, MJPG, RGB3, BGR3, GREY)");
    }
  }
  std::memset(&format, 0, sizeof format);
  format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  format.fmt.pix.pixelformat = asked_fourcc;
  format.fmt.pix.width = static_cast<std::uint32_t>(asked_width);
  format.fmt.pix.height = static_cast<std::uint32_t>(asked_height);
  format.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(VIDIOC_S_FMT, &format) != 0) {
    const int error = errno;
    if (error == EBUSY) return internal_error(what() + ": VIDIOC_S_FMT: busy (another program is streaming from it?)");
    return failure("VIDIOC_S_FMT", error, absent);
  }
  const v4l2_pix_format& pix = format.fmt.pix;
  const auto code = pixel_code_of_v4l2(pix.pixelformat);
  if (!code) {
    return bad_input(what() + ": invalid: asked for " + fourcc_text(asked_fourcc) + ", the driver gave " +
                     fourcc_text(pix.pixelformat) + ", which v4l2: does not take");
  }
  if (pix.field != V4L2_FIELD_NONE && pix.field != V4L2_FIELD_ANY) {
    return bad_input(what() + ": invalid: the driver gives interlaced frames (field " + std::to_string(pix.field) +
                     "), which v4l2: does not take");
  }
  code_ = *code;
  width_ = static_cast<int>(pix.width);
  height_ = static_cast<int>(pix.height);
  bytes_per_line_ = pix.bytesperline;

  // ---- the rate ---------------------------------------------------------
  double fps = 0;
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (options.fps) {
    parm.parm.capture.timeperframe = interval_of(*options.fps);
    if (xioctl(VIDIOC_S_PARM, &parm) == 0) {
      fps = fps_of(parm.parm.capture.timeperframe);
    } else if (errno == ENODEV) {
      return failure("VIDIOC_S_PARM", errno, absent);
    }
  } else if (xioctl(VIDIOC_G_PARM, &parm) == 0) {
    fps = fps_of(parm.parm.capture.timeperframe);
  }
  const bool rate_unknown = fps <= 0;
  if (rate_unknown) fps = options.fps.value_or(30.0);

  // ---- the report ---------------------------------------------------------
  std::vector<std::string> changes;
  if (pix.pixelformat != asked_fourcc)
    changes.push_back(fourcc_text(asked_fourcc) + " became " + fourcc_text(pix.pixelformat));
  if (width_ != asked_width || height_ != asked_height)
    changes.push_back(size_text(asked_width, asked_height) + " became " + size_text(width_, height_));
  if (options.fps && !rate_unknown && std::abs(fps - *options.fps) > 0.01)
    changes.push_back(rate_text(*options.fps) + " fps became " + rate_text(fps));
  if (options.fps && rate_unknown)
    changes.push_back("the driver does not set the rate (" + rate_text(fps) + " fps assumed)");
  adjusted = !changes.empty();
  negotiation = what() + " \"" + card + "\": " + format_text(pix.pixelformat, width_, height_, fps) +
                (adjusted ? " (adjusted: " : " (valid)");
  for (std::size_t k = 0; k < changes.size(); ++k) negotiation += (k == 0 ? "" : "; ") + changes[k];
  if (adjusted) negotiation += ")";

  // ---- the frames delivered ---------------------------------------------
  const Size2 out = delivered_size(options, open_options, width_, height_);
  auto converter =
      PixelConverter::create(PixelLayout{code_, width_, height_, bytes_per_line_}, out.width, out.height, what());
  if (!converter) return converter.error();
  converter_.emplace(std::move(*converter));
  if (code_ != PixelCode::Mjpeg && pix.sizeimage != 0 && pix.sizeimage < converter_->frame_bytes()) {
    return internal_error(what() + ": the driver's sizeimage " + std::to_string(pix.sizeimage) +
                          " is less than a frame (" + std::to_string(converter_->frame_bytes()) + " bytes)");
  }

  // ---- the buffers ----------------------------------------------------------
  v4l2_requestbuffers request{};
  request.count = options.buffers;
  request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  request.memory = V4L2_MEMORY_MMAP;
  if (xioctl(VIDIOC_REQBUFS, &request) != 0) return failure("VIDIOC_REQBUFS", errno, absent);
  if (request.count < 2)
    return internal_error(what() + ": the driver gave " + std::to_string(request.count) + " buffer(s)");
  buffers_.resize(request.count);
  for (std::uint32_t index = 0; index < request.count; ++index) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    buffer.index = index;
    if (xioctl(VIDIOC_QUERYBUF, &buffer) != 0) return failure("VIDIOC_QUERYBUF", errno, absent);
    void* address = layer_->mmap(buffer.length, PROT_READ, MAP_SHARED, fd_, static_cast<off_t>(buffer.m.offset));
    if (address == MAP_FAILED) return failure("mmap", errno, absent);
    buffers_[index].address = address;
    buffers_[index].length = buffer.length;
  }
  for (std::uint32_t index = 0; index < request.count; ++index) {
    if (!queue(index)) return failure("VIDIOC_QBUF", errno, absent);
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(VIDIOC_STREAMON, &type) != 0) return failure("VIDIOC_STREAMON", errno, absent);
  streaming_ = true;

  info_.format = converter_->output();
  info_.fps = fps;
  info_.live = true;
  info_.description = what() + " \"" + card + "\" " + format_text(pix.pixelformat, width_, height_, fps);
  if (out.width != width_ || out.height != height_)
    info_.description += ", scaled to " + size_text(out.width, out.height);
  return {};
}

ReadStatus V4l2Source::read(Frame& frame, double& timestamp, double timeout, std::string& why) {
  if (fd_ < 0 || !streaming_) {
    why = what() + ": not streaming";
    return ReadStatus::Gone;
  }
  if (held_ >= 0) {
    const int index = std::exchange(held_, -1);
    if (!queue(static_cast<std::uint32_t>(index)) && gone_errno(errno)) {
      why = what() + ": VIDIOC_QBUF: " + errno_text(errno);
      return ReadStatus::Gone;
    }
  }
  const double deadline = clock_.now() + std::max(0.0, timeout);
  bool poll_error = false;
  std::string bad;  // the last frame that came back broken
  for (;;) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    if (xioctl(VIDIOC_DQBUF, &buffer) == 0) {
      poll_error = false;
      if (buffer.index >= buffers_.size()) {
        why = what() + ": VIDIOC_DQBUF gave buffer " + std::to_string(buffer.index) + " of " +
              std::to_string(buffers_.size());
        return ReadStatus::Gone;
      }
      const Mapped& mapped = buffers_[buffer.index];
      std::string problem;
      bool ok = false;
      if ((buffer.flags & V4L2_BUF_FLAG_ERROR) != 0) {
        problem = "the driver flagged a frame as corrupt (V4L2_BUF_FLAG_ERROR)";
      } else {
        const std::size_t bytes =
            std::min<std::size_t>(buffer.bytesused != 0 ? buffer.bytesused : mapped.length, mapped.length);
        ok = converter_->convert(static_cast<const std::uint8_t*>(mapped.address), bytes, frame, problem);
      }
      if (!ok) {
        // A broken frame is dropped and its buffer goes back to the driver;
        // the next one may be fine.
        ++bad_frames_;
        bad = problem;
        spdlog::debug("{}: frame {} dropped: {}", what(), buffer.sequence, problem);
        if (!queue(buffer.index) && gone_errno(errno)) {
          why = what() + ": VIDIOC_QBUF: " + errno_text(errno);
          return ReadStatus::Gone;
        }
        if (clock_.now() >= deadline) {
          why = what() + ": " + problem;
          return ReadStatus::Transient;
        }
        continue;
      }
      double stamp =
          static_cast<double>(buffer.timestamp.tv_sec) + static_cast<double>(buffer.timestamp.tv_usec) * 1e-6;
      if (stamp <= 0) stamp = clock_.now();  // a driver that does not stamp
      if (!first_timestamp_) first_timestamp_ = stamp;
      double relative = stamp - *first_timestamp_;
      if (relative <= last_timestamp_) relative = last_timestamp_ + 1e-6;
      last_timestamp_ = relative;
      timestamp = relative;
      if (dmabuf_) {
        held_ = static_cast<int>(buffer.index);
        current_.planes[0].fd = mapped.dmabuf;
        if (current_.plane_count > 1) current_.planes[1].fd = mapped.dmabuf;
        current_.buffer_id = mapped.dmabuf_id;
      } else if (!queue(buffer.index) && gone_errno(errno)) {
        spdlog::debug("{}: VIDIOC_QBUF: {}", what(), errno_text(errno));  // the next read finds it gone
      }
      return ReadStatus::Frame;
    }
    const int error = errno;
    if (error == EIO) {
      // After POLLERR, EIO is videobuf2's queue in its error state (a driver
      // that lost the device): it needs a restart, not another try.
      why = what() + ": VIDIOC_DQBUF: " + errno_text(error);
      return poll_error ? ReadStatus::Gone : ReadStatus::Transient;
    }
    if (error != EAGAIN) {
      why = what() + ": VIDIOC_DQBUF: " + errno_text(error);
      return ReadStatus::Gone;  // ENODEV, or EINVAL: the stream is not running any more
    }
    if (poll_error) {
      why = what() + ": poll reports an error (POLLERR) and no frame comes";
      return ReadStatus::Gone;
    }
    const double remaining = deadline - clock_.now();
    if (remaining <= 0) {
      why = bad.empty() ? what() + ": no frame within " + rate_text(timeout) + " s" : what() + ": " + bad;
      return bad.empty() ? ReadStatus::Timeout : ReadStatus::Transient;
    }
    pollfd p{};
    p.fd = fd_;
    p.events = POLLIN | POLLPRI;
    const int ready = layer_->poll(&p, 1, static_cast<int>(std::ceil(remaining * 1000)));
    if (ready < 0) {
      if (errno == EINTR) continue;
      why = what() + ": poll: " + errno_text(errno);
      return ReadStatus::Gone;
    }
    if (ready == 0) continue;                                                  // the deadline check above ends it
    if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) poll_error = true;  // DQBUF says what it is
  }
}

bool V4l2Source::enable_dmabuf(std::string& why) {
  if (dmabuf_) return true;
  std::uint32_t fourcc = 0;
  int planes = 1;
  switch (code_) {
    case PixelCode::Yuyv:
      fourcc = kDrmYuyv;
      break;
    case PixelCode::Nv12:
      fourcc = kDrmNv12;
      planes = 2;
      break;
    case PixelCode::Grey:
      fourcc = kDrmR8;
      break;
    case PixelCode::Rgb24:
      fourcc = kDrmBgr888;  // DRM_FORMAT_BGR888: R, G, B in memory, as V4L2's RGB3
      break;
    case PixelCode::Bgr24:
      fourcc = kDrmRgb888;
      break;
    case PixelCode::Mjpeg:
      why = what() + ": MJPEG frames are compressed: there is nothing a GPU can import (decoded RGB is used)";
      return false;
  }
  for (std::size_t index = 0; index < buffers_.size(); ++index) {
    v4l2_exportbuffer exported{};
    exported.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    exported.index = static_cast<std::uint32_t>(index);
    exported.flags = O_RDONLY | O_CLOEXEC;
    if (xioctl(VIDIOC_EXPBUF, &exported) != 0) {
      why = what() + ": VIDIOC_EXPBUF: " + errno_text(errno) + "; frames are copied";
      for (Mapped& mapped : buffers_) {
        if (mapped.dmabuf >= 0) ::close(mapped.dmabuf);
        mapped.dmabuf = -1;
      }
      return false;
    }
    buffers_[index].dmabuf = exported.fd;
    buffers_[index].dmabuf_id = next_dmabuf_buffer_id();
  }
  current_.drm_fourcc = fourcc;
  current_.width = width_;
  current_.height = height_;
  current_.plane_count = planes;
  current_.planes[0] = DmabufPlane{-1, 0, bytes_per_line_};
  if (planes == 2)
    current_.planes[1] = DmabufPlane{-1, bytes_per_line_ * static_cast<std::uint32_t>(height_), bytes_per_line_};
  dmabuf_ = true;
  spdlog::info("{}: DMABUF export on ({} buffers, {})", what(), buffers_.size(), fourcc_text(fourcc));
  return true;
}

void V4l2Source::shutdown() {
  // Errors are ignored here: on a device that is gone every ioctl fails with
  // ENODEV, and what matters is that the mappings and fds are let go.
  if (fd_ >= 0 && streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    (void)xioctl(VIDIOC_STREAMOFF, &type);
  }
  streaming_ = false;
  for (Mapped& mapped : buffers_) {
    if (mapped.address != nullptr) (void)layer_->munmap(mapped.address, mapped.length);
    if (mapped.dmabuf >= 0) ::close(mapped.dmabuf);
  }
  if (fd_ >= 0 && !buffers_.empty()) {
    v4l2_requestbuffers request{};
    request.count = 0;
    request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    request.memory = V4L2_MEMORY_MMAP;
    (void)xioctl(VIDIOC_REQBUFS, &request);
  }
  buffers_.clear();
  if (fd_ >= 0) (void)layer_->close(fd_);
  fd_ = -1;
  held_ = -1;
  if (bad_frames_ > 0) spdlog::debug("{}: {} broken frame(s) dropped", what(), bad_frames_);
}

class V4l2Opener final : public LiveOpener {
 public:
  V4l2Opener(SourceSpec spec, V4l2Options options, std::shared_ptr<DeviceLayer> layer)
      : spec_(std::move(spec)), options_(std::move(options)), layer_(std::move(layer)) {}

  Result<std::unique_ptr<LiveSource>> open(const SourceOpenOptions& open_options, bool& absent) override {
    std::string negotiation;
    bool adjusted = false;
    auto source = open_v4l2(options_, open_options, layer_, absent, negotiation, adjusted);
    if (source && negotiation != last_negotiation_) {
      if (adjusted) {
        spdlog::warn("{}", negotiation);
      } else {
        spdlog::info("{}", negotiation);
      }
      last_negotiation_ = negotiation;
    }
    return source;
  }
  std::optional<bool> present() override { return layer_->exists(options_.path); }
  [[nodiscard]] const std::string& spec() const override { return spec_.text; }

 private:
  SourceSpec spec_;
  V4l2Options options_;
  std::shared_ptr<DeviceLayer> layer_;
  std::string last_negotiation_;
};

}  // namespace

Result<V4l2Options> v4l2_source_options(const SourceSpec& spec) {
  STFX_TRY(check_known_params(spec, {"size", "fps", "format", "buffers"}));
  V4l2Options options;
  options.path = spec.target;
  if (options.path.rfind("/dev/", 0) != 0 && options.path.find('/') == std::string::npos) {
    options.path = "/dev/" + options.path;  // v4l2:video0
  }
  STFX_TRY(read_camera_request(spec, options));
  auto buffers = count_param(spec, "buffers");
  if (!buffers) return buffers.error();
  if (*buffers) {
    if (**buffers < 2 || **buffers > 16)
      return spec_error(spec, "buffers=" + std::to_string(**buffers) + " is outside 2..16");
    options.buffers = static_cast<unsigned>(**buffers);
  }
  return options;
}

Result<std::unique_ptr<LiveSource>> open_v4l2(const V4l2Options& options, const SourceOpenOptions& open_options,
                                              std::shared_ptr<v4l2::DeviceLayer> layer, bool& absent,
                                              std::string& negotiation, bool& adjusted) {
  // The deadlines are on the layer's time, the time its poll() waits on.
  (void)open_options.clock;
  Clock& clock = layer->clock();
  auto source = std::make_unique<V4l2Source>(std::move(layer), options.path, clock);
  auto started = source->start(options, open_options, absent, negotiation, adjusted);
  if (!started) return started.error();  // the destructor closes what was opened
  return std::unique_ptr<LiveSource>(std::move(source));
}

Result<std::unique_ptr<FrameSource>> open_v4l2_source(const SourceSpec& spec, const SourceOpenOptions& open_options) {
  auto options = v4l2_source_options(spec);
  if (!options) return options.error();
  bool absent = false;
  V4l2Opener opener(spec, std::move(*options), v4l2::current_device_layer());
  auto source = opener.open(open_options, absent);
  if (!source) return source.error();
  return std::unique_ptr<FrameSource>(std::move(*source));
}

std::unique_ptr<LiveOpener> make_v4l2_opener(const SourceSpec& spec, std::shared_ptr<v4l2::DeviceLayer> layer) {
  auto options = v4l2_source_options(spec);
  if (!options) return nullptr;  // the spec was checked when parsed
  return std::make_unique<V4l2Opener>(spec, std::move(*options), std::move(layer));
}

}  // namespace stfx::capture
