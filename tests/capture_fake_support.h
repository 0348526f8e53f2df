// Shared by the camera tests: a fake V4L2 device installed under the real
// V4L2 source, on a virtual clock; capturing the log; telling a camera frame
// from a fallback frame; counting open descriptors and heap in use.
#pragma once

#include <dirent.h>
#include <malloc.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>

#include "io/format.h"
#include "live/clock.h"
#include "stv/frame.h"
#include "v4l2/fake_device.h"
#include "v4l2/v4l2_device.h"

namespace stfx::test {

// Routes spdlog into a string for the guard's lifetime (level: info, or as given).
class LogCapture {
 public:
  explicit LogCapture(spdlog::level::level_enum level = spdlog::level::info)
      : previous_(spdlog::default_logger()), previous_level_(spdlog::get_level()) {
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(stream_);
    sink->set_pattern("%l: %v");
    auto logger = std::make_shared<spdlog::logger>("capture-test", sink);
    logger->set_level(level);
    spdlog::set_default_logger(logger);
  }
  ~LogCapture() {
    spdlog::set_default_logger(previous_);
    spdlog::set_level(previous_level_);
  }
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;

  [[nodiscard]] std::string text() const { return stream_.str(); }
  [[nodiscard]] int count(const std::string& needle) const {
    const std::string all = text();
    int n = 0;
    for (std::size_t at = all.find(needle); at != std::string::npos; at = all.find(needle, at + needle.size())) ++n;
    return n;
  }
  void clear() { stream_.str(""); }

 private:
  std::ostringstream stream_;
  std::shared_ptr<spdlog::logger> previous_;
  spdlog::level::level_enum previous_level_;
};

// A fake camera (or several) installed as the device layer of v4l2: specs.
struct FakeRig {
  explicit FakeRig(capture::v4l2::FakeCamera camera = {}, Clock* use_clock = nullptr)
      : clock(use_clock != nullptr ? *use_clock : virtual_clock),
        device(std::make_shared<capture::v4l2::FakeV4l2Device>(clock)),
        guard(device) {
    device->add_camera(std::move(camera));
  }
  VirtualClock virtual_clock;
  Clock& clock;
  std::shared_ptr<capture::v4l2::FakeV4l2Device> device;
  capture::v4l2::ScopedDeviceLayer guard;
};

// The mean of a 4x4 patch of RGB at (x, y).
inline void patch_mean(const Frame& frame, int x, int y, double mean[3]) {
  mean[0] = mean[1] = mean[2] = 0;
  for (int dy = 0; dy < 4; ++dy) {
    for (int dx = 0; dx < 4; ++dx) {
      const std::uint8_t* p = frame.planes[0].row(y + dy) + static_cast<std::size_t>(x + dx) * 3;
      for (int c = 0; c < 3; ++c) mean[c] += p[c] / 16.0;
    }
  }
}

// Whether the frame carries the fake camera's signature block (top left).
inline bool is_camera_frame(const Frame& frame, bool grey = false) {
  const int block = std::max(8, std::min(frame.format.width, frame.format.height) / 6);
  double mean[3];
  patch_mean(frame, block / 2 - 2, block / 2 - 2, mean);
  const auto* s = capture::v4l2::FakeV4l2Device::kSignature;
  if (grey) {
    const double luma = (77.0 * s[0] + 150.0 * s[1] + 29.0 * s[2]) / 256.0;
    return std::abs(mean[0] - luma) < 20 && std::abs(mean[1] - luma) < 20 && std::abs(mean[2] - luma) < 20;
  }
  return std::abs(mean[0] - s[0]) < 35 && std::abs(mean[1] - s[1]) < 35 && std::abs(mean[2] - s[2]) < 35;
}

// Open descriptors of this process (what /proc/self/fd lists, less the
// directory's own).
inline int open_fd_count() {
  int count = 0;
  DIR* dir = opendir("/proc/self/fd");
  if (dir == nullptr) return -1;
  while (readdir(dir) != nullptr) ++count;
  closedir(dir);
  return count - 3;  // ".", "..", and the directory's own fd
}

// A y4m clip (one second) of flat blue, for a fallback "file loop" that can
// never be taken for a camera frame. Returns the spec (looped).
inline std::string write_blue_clip(const std::string& path, int width, int height) {
  OutputOptions options;
  options.frame_count = 30;
  options.fps = 30;
  auto writer = open_writer(path, FrameFormat{width, height, ColourModel::Yuv420}, options);
  if (!writer) return "";
  Frame frame;
  frame.allocate(FrameFormat{width, height, ColourModel::Yuv420});
  const std::uint8_t values[3] = {41, 240, 110};  // BT.601 blue
  for (int p = 0; p < 3; ++p) {
    auto& pixels = frame.planes[static_cast<std::size_t>(p)].pixels;
    std::fill(pixels.begin(), pixels.end(), values[p]);
  }
  for (int k = 0; k < 30; ++k) {
    if (!(*writer)->write(frame)) return "";
  }
  if (!(*writer)->finish()) return "";
  return "file:" + path + "?loop=1";
}

// Bytes of heap in use (glibc).
inline std::size_t heap_in_use() {
  return mallinfo2().uordblks;
}

}  // namespace stfx::test
