// The thin layer between the V4L2 source and the kernel: the handful of
// calls a V4L2 capture client makes, as virtual functions with the syscalls'
// own contract (-1 and errno on failure), so that the same source code runs
// against a real /dev/videoN (SystemDeviceLayer: plain syscalls) or against
// FakeV4l2Device (fake_device.h) in tests, and a fault-injecting decorator
// (capture/faulty/) can sit in between.
//
// Ownership: layers are shared (std::shared_ptr) by the sources and openers
// that use them; a source closes every fd and unmaps every buffer it got from
// its layer before it lets go of it.
#pragma once

#include <poll.h>
#include <sys/types.h>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "live/clock.h"

namespace stfx::capture::v4l2 {

class DeviceLayer {
 public:
  virtual ~DeviceLayer() = default;
  virtual int open(const std::string& path, int flags) = 0;
  virtual int close(int fd) = 0;
  virtual int ioctl(int fd, unsigned long request, void* argument) = 0;
  virtual int poll(struct pollfd* fds, nfds_t count, int timeout_ms) = 0;
  virtual void* mmap(std::size_t length, int protection, int flags, int fd, off_t offset) = 0;
  virtual int munmap(void* address, std::size_t length) = 0;
  // Whether the node exists now: the cheap check the supervisor makes once a
  // second while the camera is away (a stat, not an open).
  virtual bool exists(const std::string& path) = 0;
  // The /dev/video* nodes, sorted by number.
  virtual std::vector<std::string> nodes() = 0;
  // "the kernel" or "fake V4L2 device", for messages.
  [[nodiscard]] virtual std::string name() const = 0;
  // The time poll()'s timeouts and the buffers' timestamps are on: the
  // steady clock for the kernel, the fake's own (often virtual) clock.
  virtual Clock& clock() = 0;
};

// The real thing: open(2), ioctl(2), poll(2), mmap(2) (EINTR retried).
std::shared_ptr<DeviceLayer> system_device_layer();

// The layer v4l2: specs open: the system's, unless a test installed another.
std::shared_ptr<DeviceLayer> current_device_layer();

// Installs `layer` for v4l2: specs opened while the guard lives (tests and
// benchmarks, which run a fake device under the real source code). Not
// thread-safe against concurrent opens; guards nest.
class ScopedDeviceLayer {
 public:
  explicit ScopedDeviceLayer(std::shared_ptr<DeviceLayer> layer);
  ~ScopedDeviceLayer();
  ScopedDeviceLayer(const ScopedDeviceLayer&) = delete;
  ScopedDeviceLayer& operator=(const ScopedDeviceLayer&) = delete;

 private:
  std::shared_ptr<DeviceLayer> previous_;
};

// "ENODEV (No such device)".
std::string errno_text(int error);

}  // namespace stfx::capture::v4l2
