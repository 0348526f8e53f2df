#include "v4l2/fake_device.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <turbojpeg.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <utility>

namespace stfx::capture::v4l2 {

namespace {

constexpr std::uint32_t kOffsetStep = 1U << 24;  // QUERYBUF offset cookie of buffer k: k * step

int fail(int error) {
  errno = error;
  return -1;
}

void copy_text(std::uint8_t* target, std::size_t size, const std::string& text) {
  std::memset(target, 0, size);
  std::memcpy(target, text.data(), std::min(size - 1, text.size()));
}

std::uint8_t clamp_byte(int value) {
  return static_cast<std::uint8_t>(std::clamp(value, 0, 255));
}

// BT.601 limited range, the way a webcam's YUV comes.
void rgb_to_yuv(const std::uint8_t* p, int& y, int& u, int& v) {
  const int r = p[0];
  const int g = p[1];
  const int b = p[2];
  y = 16 + ((66 * r + 129 * g + 25 * b + 128) >> 8);
  u = 128 + ((-38 * r - 74 * g + 112 * b + 128) >> 8);
  v = 128 + ((112 * r - 94 * g - 18 * b + 128) >> 8);
}

std::uint32_t packed_line(PixelCode code, int width) {
  switch (code) {
    case PixelCode::Yuyv:
      return static_cast<std::uint32_t>(width) * 2;
    case PixelCode::Rgb24:
    case PixelCode::Bgr24:
      return static_cast<std::uint32_t>(width) * 3;
    case PixelCode::Nv12:
    case PixelCode::Grey:
      return static_cast<std::uint32_t>(width);
    case PixelCode::Mjpeg:
      break;
  }
  return 0;
}

// Buffer indices in order, in a ring sized at REQBUFS: a driver's lists are
// bounded by its buffers, and a DQBUF must not allocate (the allocation tests
// count the whole capture path, fake included).
class IndexQueue {
 public:
  void reset(std::size_t capacity) {
    slots_.assign(capacity + 1, 0);
    head_ = tail_ = 0;
  }
  [[nodiscard]] bool empty() const { return head_ == tail_; }
  void push_back(std::size_t index) {
    slots_[tail_] = index;
    tail_ = (tail_ + 1) % slots_.size();
  }
  [[nodiscard]] std::size_t front() const { return slots_[head_]; }
  void pop_front() { head_ = (head_ + 1) % slots_.size(); }
  void clear() { head_ = tail_ = 0; }

 private:
  std::vector<std::size_t> slots_;
  std::size_t head_ = 0;
  std::size_t tail_ = 0;
};

}  // namespace

struct FakeV4l2Device::Buffer {
  int memfd = -1;
  std::uint8_t* memory = nullptr;  // the device's own mapping
  std::size_t length = 0;
  bool queued = false;
  bool done = false;
  std::uint32_t bytesused = 0;
  std::uint32_t sequence = 0;
  double timestamp = 0;
};

// One plug-in of a camera: what its fds see. Unplugging kills the instance
// (its fds get ENODEV until closed); replugging makes a new one.
struct FakeV4l2Device::Instance {
  const FakeCamera* options = nullptr;
  bool alive = true;
  bool stalled = false;
  PixelCode code = PixelCode::Yuyv;
  int width = 0;
  int height = 0;
  std::uint32_t bytes_per_line = 0;
  std::uint32_t size_image = 0;
  int rate = 30;
  std::vector<Buffer> buffers;
  int owner = -1;  // the fd that allocated the buffers
  bool streaming = false;
  IndexQueue queued;  // indices, in queueing order
  IndexQueue ready;   // filled, waiting for DQBUF
  double next_due = 0;
  std::uint32_t sequence = 0;
  std::shared_ptr<const Pattern> pattern;
};

struct FakeV4l2Device::Camera {
  FakeCamera options;
  bool present = true;
  bool stalled = false;
  std::shared_ptr<Instance> instance;
};

struct FakeV4l2Device::Handle {
  std::shared_ptr<Instance> instance;
};

void FakeV4l2Device::draw_pattern(int width, int height, int index, int frames, std::uint8_t* rgb) {
  const int bar_width = std::max(2, width / 8);
  const int bar = frames > 0 ? (index % frames) * (width - bar_width) / std::max(1, frames - 1) : 0;
  const int block = std::max(8, std::min(width, height) / 6);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      std::uint8_t* p = rgb + (static_cast<std::size_t>(y) * width + x) * 3;
      if (x < block && y < block) {
        p[0] = kSignature[0];
        p[1] = kSignature[1];
        p[2] = kSignature[2];
      } else if (x >= bar && x < bar + bar_width) {
        p[0] = p[1] = p[2] = 235;
      } else {
        p[0] = static_cast<std::uint8_t>(x * 200 / std::max(1, width - 1) + 20);
        p[1] = static_cast<std::uint8_t>(y * 200 / std::max(1, height - 1) + 20);
        p[2] = 110;
      }
    }
  }
}

FakeV4l2Device::FakeV4l2Device(Clock& clock) : clock_(clock) {}

FakeV4l2Device::~FakeV4l2Device() {
  for (auto& [fd, handle] : handles_) ::close(fd);
  for (auto& [address, mapping] : mappings_) ::munmap(address, mapping.length);
  for (auto& camera : cameras_) {
    if (camera->instance) free_buffers(*camera->instance);
  }
}

void FakeV4l2Device::add_camera(FakeCamera camera) {
  const std::lock_guard lock(mutex_);
  auto added = std::make_unique<Camera>();
  added->options = std::move(camera);
  added->instance = std::make_shared<Instance>();
  added->instance->options = &added->options;
  cameras_.push_back(std::move(added));
}

FakeV4l2Device::Camera* FakeV4l2Device::find(const std::string& path) {
  for (auto& camera : cameras_) {
    if (camera->options.path == path) return camera.get();
  }
  return nullptr;
}

void FakeV4l2Device::unplug(const std::string& path) {
  const std::lock_guard lock(mutex_);
  Camera* camera = find(path);
  if (camera == nullptr || !camera->present) return;
  camera->present = false;
  camera->instance->alive = false;
  changed_.notify_all();
}

void FakeV4l2Device::replug(const std::string& path) {
  const std::lock_guard lock(mutex_);
  Camera* camera = find(path);
  if (camera == nullptr || camera->present) return;
  camera->present = true;
  // The old instance lives on in the handles still open on it (dead).
  camera->instance = std::make_shared<Instance>();
  camera->instance->options = &camera->options;
  camera->instance->stalled = camera->stalled;
  changed_.notify_all();
}

void FakeV4l2Device::stall(const std::string& path, bool stalled) {
  const std::lock_guard lock(mutex_);
  Camera* camera = find(path);
  if (camera == nullptr) return;
  camera->stalled = stalled;
  camera->instance->stalled = stalled;
  if (!stalled) camera->instance->next_due = clock_.now() + 1.0 / camera->instance->rate;
  changed_.notify_all();
}

FakeV4l2Device::Stats FakeV4l2Device::stats() const {
  const std::lock_guard lock(mutex_);
  Stats stats = stats_;
  stats.open_fds = static_cast<int>(handles_.size());
  stats.mappings = static_cast<int>(mappings_.size());
  return stats;
}

FakeV4l2Device::Handle* FakeV4l2Device::handle_of(int fd) {
  const auto found = handles_.find(fd);
  return found == handles_.end() ? nullptr : found->second.get();
}

int FakeV4l2Device::open(const std::string& path, int /*flags*/) {
  const std::lock_guard lock(mutex_);
  Camera* camera = find(path);
  if (camera == nullptr || !camera->present) {
    ++stats_.failed_opens;
    return fail(ENOENT);
  }
  // A real descriptor, so that a leaked open shows in /proc/self/fd.
  const int fd = ::eventfd(0, EFD_CLOEXEC);
  if (fd < 0) return -1;
  auto handle = std::make_unique<Handle>();
  handle->instance = camera->instance;
  Instance& instance = *camera->instance;
  if (instance.width == 0) {
    // The driver's default format: the first of each list.
    instance.code = camera->options.formats.front();
    instance.width = camera->options.sizes.front().width;
    instance.height = camera->options.sizes.front().height;
    instance.rate = camera->options.rates.front();
    instance.bytes_per_line = instance.code == PixelCode::Mjpeg
                                  ? 0
                                  : packed_line(instance.code, instance.width) + camera->options.row_padding;
    instance.size_image = instance.code == PixelCode::Mjpeg
                              ? static_cast<std::uint32_t>(instance.width * instance.height * 2)
                              : instance.bytes_per_line * static_cast<std::uint32_t>(instance.height) *
                                    (instance.code == PixelCode::Nv12 ? 3 : 2) / 2;
    if (instance.code != PixelCode::Nv12 && instance.code != PixelCode::Mjpeg)
      instance.size_image = instance.bytes_per_line * static_cast<std::uint32_t>(instance.height);
  }
  handles_.emplace(fd, std::move(handle));
  ++stats_.opens;
  return fd;
}

int FakeV4l2Device::close(int fd) {
  const std::lock_guard lock(mutex_);
  Handle* handle = handle_of(fd);
  if (handle == nullptr) return fail(EBADF);
  Instance& instance = *handle->instance;
  if (instance.owner == fd) {
    // Closing the owner stops streaming and frees the buffers (mappings a
    // client still holds stay valid, as with the kernel's).
    instance.streaming = false;
    free_buffers(instance);
  }
  handles_.erase(fd);
  ::close(fd);
  return 0;
}

void FakeV4l2Device::free_buffers(Instance& instance) {
  for (Buffer& buffer : instance.buffers) {
    if (buffer.memory != nullptr) ::munmap(buffer.memory, buffer.length);
    if (buffer.memfd >= 0) ::close(buffer.memfd);
  }
  stats_.buffers -= static_cast<int>(instance.buffers.size());
  instance.buffers.clear();
  instance.queued.clear();
  instance.ready.clear();
  instance.owner = -1;
  instance.streaming = false;
}

std::shared_ptr<const FakeV4l2Device::Pattern> FakeV4l2Device::pattern_for(const Instance& instance) {
  const FakeCamera& options = *instance.options;
  const std::string key = std::to_string(static_cast<int>(instance.code)) + ":" + std::to_string(instance.width) + "x" +
                          std::to_string(instance.height) + ":" + std::to_string(instance.bytes_per_line) + ":" +
                          std::to_string(options.pattern_frames);
  if (auto found = patterns_.find(key); found != patterns_.end()) return found->second;
  auto pattern = std::make_shared<Pattern>();
  const int w = instance.width;
  const int h = instance.height;
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
  tjhandle compressor = instance.code == PixelCode::Mjpeg ? tjInitCompress() : nullptr;
  for (int k = 0; k < options.pattern_frames; ++k) {
    draw_pattern(w, h, k, options.pattern_frames, rgb.data());
    std::vector<std::uint8_t> frame;
    const std::size_t line = instance.bytes_per_line;
    auto at = [&](int x, int y) { return rgb.data() + (static_cast<std::size_t>(y) * w + x) * 3; };
    switch (instance.code) {
      case PixelCode::Rgb24:
      case PixelCode::Bgr24:
        frame.assign(line * h, 0);
        for (int y = 0; y < h; ++y) {
          for (int x = 0; x < w; ++x) {
            std::uint8_t* out = frame.data() + y * line + static_cast<std::size_t>(x) * 3;
            const std::uint8_t* in = at(x, y);
            const bool swap = instance.code == PixelCode::Bgr24;
            out[0] = in[swap ? 2 : 0];
            out[1] = in[1];
            out[2] = in[swap ? 0 : 2];
          }
        }
        break;
      case PixelCode::Grey:
        frame.assign(line * h, 0);
        for (int y = 0; y < h; ++y) {
          for (int x = 0; x < w; ++x) {
            const std::uint8_t* in = at(x, y);
            frame[y * line + x] = clamp_byte((77 * in[0] + 150 * in[1] + 29 * in[2] + 128) >> 8);
          }
        }
        break;
      case PixelCode::Yuyv:
        frame.assign(line * h, 0);
        for (int y = 0; y < h; ++y) {
          for (int x = 0; x + 1 < w; x += 2) {
            int y0 = 0, u0 = 0, v0 = 0, y1 = 0, u1 = 0, v1 = 0;
            rgb_to_yuv(at(x, y), y0, u0, v0);
            rgb_to_yuv(at(x + 1, y), y1, u1, v1);
            std::uint8_t* out = frame.data() + y * line + static_cast<std::size_t>(x) * 2;
            out[0] = clamp_byte(y0);
            out[1] = clamp_byte((u0 + u1 + 1) / 2);
            out[2] = clamp_byte(y1);
            out[3] = clamp_byte((v0 + v1 + 1) / 2);
          }
        }
        break;
      case PixelCode::Nv12: {
        frame.assign(line * h * 3 / 2, 0);
        std::uint8_t* chroma = frame.data() + line * h;
        for (int y = 0; y < h; ++y) {
          for (int x = 0; x < w; ++x) {
            int luma = 0, u = 0, v = 0;
            rgb_to_yuv(at(x, y), luma, u, v);
            frame[y * line + x] = clamp_byte(luma);
          }
        }
        for (int y = 0; y + 1 < h; y += 2) {
          for (int x = 0; x + 1 < w; x += 2) {
            int su = 0, sv = 0;
            for (int dy = 0; dy < 2; ++dy) {
              for (int dx = 0; dx < 2; ++dx) {
                int luma = 0, u = 0, v = 0;
                rgb_to_yuv(at(x + dx, y + dy), luma, u, v);
                su += u;
                sv += v;
              }
            }
            std::uint8_t* out = chroma + (y / 2) * line + static_cast<std::size_t>(x);
            out[0] = clamp_byte((su + 2) / 4);
            out[1] = clamp_byte((sv + 2) / 4);
          }
        }
        break;
      }
      case PixelCode::Mjpeg: {
        unsigned char* jpeg = nullptr;
        unsigned long size = 0;
        if (compressor != nullptr &&
            tjCompress2(compressor, rgb.data(), w, w * 3, h, TJPF_RGB, &jpeg, &size, TJSAMP_422, 85, 0) == 0) {
          frame.assign(jpeg, jpeg + size);
        }
        tjFree(jpeg);
        break;
      }
    }
    pattern->push_back(std::move(frame));
  }
  if (compressor != nullptr) tjDestroy(compressor);
  patterns_.emplace(key, pattern);
  return pattern;
}

void FakeV4l2Device::produce(Instance& instance, double now) {
  if (!instance.streaming || !instance.alive) return;
  const double interval = 1.0 / instance.rate;
  if (instance.stalled) {
    instance.next_due = now + interval;
    return;
  }
  // More than a second behind (a client that stopped reading): the frames in
  // between are gone, as with a real camera.
  if (now - instance.next_due > 1.0) {
    const auto skipped = static_cast<std::uint32_t>((now - instance.next_due) / interval);
    instance.sequence += skipped;
    stats_.dropped += skipped;
    instance.next_due += skipped * interval;
  }
  while (now >= instance.next_due) {
    if (instance.queued.empty()) {
      ++instance.sequence;  // no buffer to fill: the driver drops the frame
      ++stats_.dropped;
    } else {
      const std::size_t index = instance.queued.front();
      instance.queued.pop_front();
      Buffer& buffer = instance.buffers[index];
      const auto& frame = (*instance.pattern)[instance.sequence % instance.pattern->size()];
      const std::size_t bytes = std::min(frame.size(), buffer.length);
      std::memcpy(buffer.memory, frame.data(), bytes);
      buffer.bytesused = static_cast<std::uint32_t>(bytes);
      buffer.sequence = instance.sequence++;
      buffer.timestamp = instance.next_due;
      buffer.queued = false;
      buffer.done = true;
      instance.ready.push_back(index);
    }
    instance.next_due += interval;
  }
}

void FakeV4l2Device::wait(std::unique_lock<std::mutex>& lock, double until) {
  if (clock_.is_virtual()) {
    clock_.wait_until(until);
    return;
  }
  const double seconds = until - clock_.now();
  if (seconds <= 0) return;
  changed_.wait_for(lock, std::chrono::duration<double>(seconds));
}

int FakeV4l2Device::poll(struct pollfd* fds, nfds_t count, int timeout_ms) {
  std::unique_lock lock(mutex_);
  ++stats_.polls;
  const double deadline = clock_.now() + (timeout_ms < 0 ? 3600.0 : timeout_ms / 1000.0);
  for (;;) {
    int ready = 0;
    double wake = deadline;
    const double now = clock_.now();
    for (nfds_t k = 0; k < count; ++k) {
      pollfd& p = fds[k];
      p.revents = 0;
      Handle* handle = handle_of(p.fd);
      if (handle == nullptr) {
        p.revents = POLLNVAL;
      } else if (!handle->instance->alive) {
        p.revents = POLLERR | POLLHUP | POLLPRI;  // what v4l2-dev gives for an unregistered node
      } else if (!handle->instance->streaming) {
        p.revents = POLLERR;
      } else {
        Instance& instance = *handle->instance;
        produce(instance, now);
        if (!instance.ready.empty()) {
          p.revents = static_cast<short>(p.events & (POLLIN | POLLRDNORM));
        } else if (!instance.stalled && !instance.queued.empty()) {
          wake = std::min(wake, instance.next_due);
        }
      }
      if (p.revents != 0) ++ready;
    }
    if (ready > 0 || timeout_ms == 0 || now >= deadline) return ready;
    wait(lock, wake);
  }
}

void* FakeV4l2Device::mmap(std::size_t length, int protection, int flags, int fd, off_t offset) {
  const std::lock_guard lock(mutex_);
  Handle* handle = handle_of(fd);
  if (handle == nullptr) {
    errno = EBADF;
    return MAP_FAILED;
  }
  Instance& instance = *handle->instance;
  if (!instance.alive) {
    errno = ENODEV;
    return MAP_FAILED;
  }
  const auto index = static_cast<std::size_t>(offset / kOffsetStep);
  if (offset % kOffsetStep != 0 || index >= instance.buffers.size() || length > instance.buffers[index].length ||
      (flags & MAP_SHARED) == 0) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  void* address = ::mmap(nullptr, length, protection, MAP_SHARED, instance.buffers[index].memfd, 0);
  if (address == MAP_FAILED) return MAP_FAILED;
  mappings_.emplace(address, Mapping{length, &instance});
  return address;
}

int FakeV4l2Device::munmap(void* address, std::size_t length) {
  const std::lock_guard lock(mutex_);
  const auto found = mappings_.find(address);
  if (found == mappings_.end() || found->second.length != length) return fail(EINVAL);
  mappings_.erase(found);
  return ::munmap(address, length);
}

bool FakeV4l2Device::exists(const std::string& path) {
  const std::lock_guard lock(mutex_);
  ++stats_.exists_checks;
  const Camera* camera = find(path);
  return camera != nullptr && camera->present;
}

std::vector<std::string> FakeV4l2Device::nodes() {
  const std::lock_guard lock(mutex_);
  std::vector<std::string> paths;
  for (const auto& camera : cameras_) {
    if (camera->present) paths.push_back(camera->options.path);
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

int FakeV4l2Device::ioctl(int fd, unsigned long request, void* argument) {
  std::unique_lock lock(mutex_);
  Handle* handle = handle_of(fd);
  if (handle == nullptr) return fail(EBADF);
  if (!handle->instance->alive) return fail(ENODEV);
  if (argument == nullptr) return fail(EFAULT);
  return do_ioctl(fd, *handle, request, argument);
}

int FakeV4l2Device::do_ioctl(int fd, Handle& handle, unsigned long request, void* argument) {
  Instance& instance = *handle.instance;
  const FakeCamera& options = *instance.options;
  auto supports = [&](std::uint32_t fourcc) {
    for (const PixelCode code : options.formats) {
      if (v4l2_fourcc_of(code) == fourcc) return true;
    }
    return false;
  };
  auto listed_size = [&](std::uint32_t width, std::uint32_t height) {
    for (const Size2& size : options.sizes) {
      if (static_cast<std::uint32_t>(size.width) == width && static_cast<std::uint32_t>(size.height) == height)
        return true;
    }
    return false;
  };
  // The driver's adjustment of a requested format: an unknown pixel format
  // becomes the default one, the size the nearest offered.
  auto adjust = [&](v4l2_format& format) {
    v4l2_pix_format& pix = format.fmt.pix;
    if (!supports(pix.pixelformat)) pix.pixelformat = v4l2_fourcc_of(options.formats.front());
    const Size2* best = &options.sizes.front();
    double best_distance = std::numeric_limits<double>::max();
    for (const Size2& size : options.sizes) {
      const double distance = std::abs(static_cast<double>(size.width) - pix.width) +
                              std::abs(static_cast<double>(size.height) - pix.height);
      if (distance < best_distance) {
        best_distance = distance;
        best = &size;
      }
    }
    pix.width = static_cast<std::uint32_t>(best->width);
    pix.height = static_cast<std::uint32_t>(best->height);
    pix.field = V4L2_FIELD_NONE;
    const PixelCode code = *pixel_code_of_v4l2(pix.pixelformat);
    if (code == PixelCode::Mjpeg) {
      pix.bytesperline = 0;
      pix.sizeimage = pix.width * pix.height * 2;
    } else {
      pix.bytesperline = packed_line(code, best->width) + options.row_padding;
      pix.sizeimage = pix.bytesperline * pix.height * (code == PixelCode::Nv12 ? 3U : 2U) / 2U;
      if (code != PixelCode::Nv12) pix.sizeimage = pix.bytesperline * pix.height;
    }
    pix.colorspace = code == PixelCode::Mjpeg ? V4L2_COLORSPACE_JPEG : V4L2_COLORSPACE_SRGB;
    pix.priv = 0;
    pix.flags = 0;
  };

  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto& caps = *static_cast<v4l2_capability*>(argument);
      std::memset(&caps, 0, sizeof caps);
      copy_text(caps.driver, sizeof caps.driver, options.driver);
      copy_text(caps.card, sizeof caps.card, options.card);
      copy_text(caps.bus_info, sizeof caps.bus_info, options.bus);
      caps.version = (6U << 16) | (1U << 8);
      caps.device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      caps.capabilities = caps.device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto& desc = *static_cast<v4l2_fmtdesc*>(argument);
      if (desc.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || desc.index >= options.formats.size()) return fail(EINVAL);
      const PixelCode code = options.formats[desc.index];
      const std::uint32_t index = desc.index;
      std::memset(&desc, 0, sizeof desc);
      desc.index = index;
      desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      desc.pixelformat = v4l2_fourcc_of(code);
      desc.flags = code == PixelCode::Mjpeg ? V4L2_FMT_FLAG_COMPRESSED : 0;
      copy_text(desc.description, sizeof desc.description,
                code == PixelCode::Mjpeg ? "Motion-JPEG" : fourcc_text(desc.pixelformat));
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
      auto& sizes = *static_cast<v4l2_frmsizeenum*>(argument);
      if (!supports(sizes.pixel_format) || sizes.index >= options.sizes.size()) return fail(EINVAL);
      sizes.type = V4L2_FRMSIZE_TYPE_DISCRETE;
      sizes.discrete.width = static_cast<std::uint32_t>(options.sizes[sizes.index].width);
      sizes.discrete.height = static_cast<std::uint32_t>(options.sizes[sizes.index].height);
      return 0;
    }
    case VIDIOC_ENUM_FRAMEINTERVALS: {
      auto& interval = *static_cast<v4l2_frmivalenum*>(argument);
      if (!supports(interval.pixel_format) || !listed_size(interval.width, interval.height) ||
          interval.index >= options.rates.size())
        return fail(EINVAL);
      interval.type = V4L2_FRMIVAL_TYPE_DISCRETE;
      interval.discrete.numerator = 1;
      interval.discrete.denominator = static_cast<std::uint32_t>(options.rates[interval.index]);
      return 0;
    }
    case VIDIOC_G_FMT: {
      auto& format = *static_cast<v4l2_format*>(argument);
      if (format.type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      std::memset(&format.fmt, 0, sizeof format.fmt);
      v4l2_pix_format& pix = format.fmt.pix;
      pix.pixelformat = v4l2_fourcc_of(instance.code);
      pix.width = static_cast<std::uint32_t>(instance.width);
      pix.height = static_cast<std::uint32_t>(instance.height);
      adjust(format);
      return 0;
    }
    case VIDIOC_TRY_FMT:
    case VIDIOC_S_FMT: {
      auto& format = *static_cast<v4l2_format*>(argument);
      if (format.type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      if (request == VIDIOC_S_FMT && !instance.buffers.empty()) return fail(EBUSY);
      adjust(format);
      if (request == VIDIOC_S_FMT) {
        const v4l2_pix_format& pix = format.fmt.pix;
        instance.code = *pixel_code_of_v4l2(pix.pixelformat);
        instance.width = static_cast<int>(pix.width);
        instance.height = static_cast<int>(pix.height);
        instance.bytes_per_line = pix.bytesperline;
        instance.size_image = pix.sizeimage;
      }
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto& parm = *static_cast<v4l2_streamparm*>(argument);
      if (parm.type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      if (request == VIDIOC_S_PARM) {
        const v4l2_fract asked = parm.parm.capture.timeperframe;
        if (asked.numerator != 0 && asked.denominator != 0) {
          const double fps = static_cast<double>(asked.denominator) / asked.numerator;
          int best = options.rates.front();
          for (const int rate : options.rates) {
            if (std::abs(rate - fps) < std::abs(best - fps)) best = rate;
          }
          if (instance.streaming) return fail(EBUSY);
          instance.rate = best;
        }
      }
      std::memset(&parm.parm, 0, sizeof parm.parm);
      parm.parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      parm.parm.capture.timeperframe.numerator = 1;
      parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(instance.rate);
      parm.parm.capture.readbuffers = 0;
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto& req = *static_cast<v4l2_requestbuffers*>(argument);
      if (req.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || req.memory != V4L2_MEMORY_MMAP) return fail(EINVAL);
      if (instance.owner >= 0 && instance.owner != fd) return fail(EBUSY);
      if (instance.streaming) return fail(EBUSY);
      // videobuf2 refuses to free buffers a client still has mapped.
      if (!instance.buffers.empty()) {
        for (const auto& [address, mapping] : mappings_) {
          if (mapping.instance == &instance) return fail(EBUSY);
        }
        free_buffers(instance);
      }
      if (req.count == 0) {
        req.capabilities = V4L2_BUF_CAP_SUPPORTS_MMAP;
        return 0;
      }
      const unsigned count = std::clamp(req.count, 2U, options.max_buffers);
      for (unsigned k = 0; k < count; ++k) {
        Buffer buffer;
        buffer.length = instance.size_image;
        buffer.memfd = ::memfd_create("stfx-fake-v4l2", MFD_CLOEXEC);
        if (buffer.memfd < 0 || ::ftruncate(buffer.memfd, static_cast<off_t>(buffer.length)) != 0) {
          const int error = errno;
          if (buffer.memfd >= 0) ::close(buffer.memfd);
          free_buffers(instance);
          return fail(error == 0 ? ENOMEM : error);
        }
        void* memory = ::mmap(nullptr, buffer.length, PROT_READ | PROT_WRITE, MAP_SHARED, buffer.memfd, 0);
        if (memory == MAP_FAILED) {
          ::close(buffer.memfd);
          free_buffers(instance);
          return fail(ENOMEM);
        }
        buffer.memory = static_cast<std::uint8_t*>(memory);
        instance.buffers.push_back(buffer);
        ++stats_.buffers;
      }
      instance.owner = fd;
      instance.queued.reset(count);
      instance.ready.reset(count);
      instance.pattern = pattern_for(instance);
      req.count = count;
      req.capabilities = V4L2_BUF_CAP_SUPPORTS_MMAP;
      return 0;
    }
    case VIDIOC_QUERYBUF:
    case VIDIOC_QBUF:
    case VIDIOC_DQBUF: {
      auto& buf = *static_cast<v4l2_buffer*>(argument);
      if (buf.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || buf.memory != V4L2_MEMORY_MMAP) return fail(EINVAL);
      if (instance.owner != fd) return fail(EBUSY);
      auto describe = [&](std::size_t index) {
        const Buffer& buffer = instance.buffers[index];
        buf.index = static_cast<std::uint32_t>(index);
        buf.length = static_cast<std::uint32_t>(buffer.length);
        buf.m.offset = static_cast<std::uint32_t>(index) * kOffsetStep;
        buf.bytesused = buffer.done ? buffer.bytesused : 0;
        buf.field = V4L2_FIELD_NONE;
        buf.sequence = buffer.sequence;
        buf.flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_EOF;
        if (buffer.queued) buf.flags |= V4L2_BUF_FLAG_QUEUED;
        if (buffer.done) buf.flags |= V4L2_BUF_FLAG_DONE;
        const double whole = std::floor(buffer.timestamp);
        buf.timestamp.tv_sec = static_cast<time_t>(whole);
        buf.timestamp.tv_usec = static_cast<suseconds_t>(std::lround((buffer.timestamp - whole) * 1e6));
      };
      if (request == VIDIOC_DQBUF) {
        if (!instance.streaming) return fail(EINVAL);
        produce(instance, clock_.now());
        if (instance.ready.empty()) return fail(EAGAIN);  // the source opens O_NONBLOCK
        const std::size_t index = instance.ready.front();
        instance.ready.pop_front();
        describe(index);
        instance.buffers[index].done = false;
        ++stats_.frames;
        return 0;
      }
      if (buf.index >= instance.buffers.size()) return fail(EINVAL);
      if (request == VIDIOC_QUERYBUF) {
        describe(buf.index);
        return 0;
      }
      Buffer& buffer = instance.buffers[buf.index];
      if (buffer.queued || buffer.done) return fail(EINVAL);
      buffer.queued = true;
      instance.queued.push_back(buf.index);
      describe(buf.index);
      return 0;
    }
    case VIDIOC_STREAMON:
    case VIDIOC_STREAMOFF: {
      const auto type = *static_cast<int*>(argument);
      if (type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      if (instance.owner != fd) return fail(instance.owner < 0 ? EINVAL : EBUSY);
      if (request == VIDIOC_STREAMON) {
        if (instance.streaming) return 0;
        instance.streaming = true;
        instance.sequence = 0;
        instance.next_due = clock_.now() + 1.0 / instance.rate;
        changed_.notify_all();
        return 0;
      }
      instance.streaming = false;
      instance.queued.clear();
      instance.ready.clear();
      for (Buffer& buffer : instance.buffers) buffer.queued = buffer.done = false;
      return 0;
    }
    case VIDIOC_EXPBUF: {
      auto& exp = *static_cast<v4l2_exportbuffer*>(argument);
      if (!options.can_export) return fail(ENOTTY);
      if (exp.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || exp.index >= instance.buffers.size() || exp.plane != 0)
        return fail(EINVAL);
      const int exported = ::fcntl(instance.buffers[exp.index].memfd, F_DUPFD_CLOEXEC, 0);
      if (exported < 0) return -1;
      exp.fd = exported;
      return 0;
    }
    default:
      return fail(ENOTTY);
  }
}

}  // namespace stfx::capture::v4l2
