#include "v4l2/v4l2_device.h"

#include "live_source.h"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <utility>

namespace stfx::capture::v4l2 {

namespace {

class SystemDeviceLayer final : public DeviceLayer {
 public:
  int open(const std::string& path, int flags) override {
    for (;;) {
      const int fd = ::open(path.c_str(), flags);  // NOLINT(cppcoreguidelines-pro-type-vararg)
      if (fd >= 0 || errno != EINTR) return fd;
    }
  }
  int close(int fd) override { return ::close(fd); }
  int ioctl(int fd, unsigned long request, void* argument) override {
    for (;;) {
      const int result = ::ioctl(fd, request, argument);  // NOLINT(cppcoreguidelines-pro-type-vararg)
      if (result >= 0 || errno != EINTR) return result;
    }
  }
  int poll(struct pollfd* fds, nfds_t count, int timeout_ms) override {
    // EINTR is returned as is: the caller recomputes its remaining time.
    return ::poll(fds, count, timeout_ms);
  }
  void* mmap(std::size_t length, int protection, int flags, int fd, off_t offset) override {
    return ::mmap(nullptr, length, protection, flags, fd, offset);
  }
  int munmap(void* address, std::size_t length) override { return ::munmap(address, length); }
  bool exists(const std::string& path) override {
    struct stat info {};
    return ::stat(path.c_str(), &info) == 0 && S_ISCHR(info.st_mode);
  }
  std::vector<std::string> nodes() override {
    std::vector<std::pair<int, std::string>> found;
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator("/dev", error)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("video", 0) != 0 || name.size() == 5) continue;
      const std::string digits = name.substr(5);
      if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
      if (digits.size() > 6) continue;
      found.emplace_back(std::stoi(digits), entry.path().string());
    }
    std::sort(found.begin(), found.end());
    std::vector<std::string> paths;
    paths.reserve(found.size());
    for (auto& [number, path] : found) paths.push_back(std::move(path));
    return paths;
  }
  [[nodiscard]] std::string name() const override { return "the kernel"; }
  Clock& clock() override { return real_clock(); }
};

std::mutex g_layer_mutex;
std::shared_ptr<DeviceLayer> g_override;

}  // namespace

std::shared_ptr<DeviceLayer> system_device_layer() {
  static const std::shared_ptr<DeviceLayer> layer = std::make_shared<SystemDeviceLayer>();
  return layer;
}

std::shared_ptr<DeviceLayer> current_device_layer() {
  const std::lock_guard lock(g_layer_mutex);
  return g_override ? g_override : system_device_layer();
}

ScopedDeviceLayer::ScopedDeviceLayer(std::shared_ptr<DeviceLayer> layer) {
  const std::lock_guard lock(g_layer_mutex);
  previous_ = std::exchange(g_override, std::move(layer));
}

ScopedDeviceLayer::~ScopedDeviceLayer() {
  const std::lock_guard lock(g_layer_mutex);
  g_override = std::move(previous_);
}

std::string errno_text(int error) {
  const char* name = nullptr;
  switch (error) {
    case ENODEV:
      name = "ENODEV";
      break;
    case ENOENT:
      name = "ENOENT";
      break;
    case ENXIO:
      name = "ENXIO";
      break;
    case EIO:
      name = "EIO";
      break;
    case EINVAL:
      name = "EINVAL";
      break;
    case EBUSY:
      name = "EBUSY";
      break;
    case EAGAIN:
      name = "EAGAIN";
      break;
    case ENOTTY:
      name = "ENOTTY";
      break;
    case EACCES:
      name = "EACCES";
      break;
    case EPIPE:
      name = "EPIPE";
      break;
    case ENOMEM:
      name = "ENOMEM";
      break;
    case EBADF:
      name = "EBADF";
      break;
    case EPERM:
      name = "EPERM";
      break;
    default:
      break;
  }
  const std::string text = std::strerror(error);
  return name == nullptr ? "errno " + std::to_string(error) + " (" + text + ")" : std::string(name) + " (" + text + ")";
}

}  // namespace stfx::capture::v4l2
