// A fake V4L2 device layer: cameras that answer the ioctls a capture client
// makes the way a driver does (videobuf2's rules: buffers owned by one fd,
// EBUSY while streaming, sizes adjusted to the nearest one offered), so the
// real V4L2 source code runs in tests, benchmarks and rehearsals without a
// camera:
//
//   QUERYCAP, ENUM_FMT, ENUM_FRAMESIZES, ENUM_FRAMEINTERVALS, G/S/TRY_FMT,
//   G/S_PARM, REQBUFS, QUERYBUF, QBUF, DQBUF, STREAMON/OFF, EXPBUF; mmap of
//   its buffers (memfds, so mappings and exported fds are real); poll.
//
// Frames come at the negotiated rate on the given clock (a VirtualClock makes
// poll's waiting advance time instead of sleeping): a moving pattern in the
// chosen pixel format (YUYV, NV12, GREY, RGB24, BGR24, MJPEG via libjpeg-
// turbo's compressor), rendered once per format and size so that a DQBUF only
// costs the copy a camera's DMA would make. unplug() makes the node vanish and
// every call on its open fds fail with ENODEV (poll: POLLERR|POLLHUP), as a
// USB camera pulled out does; replug() brings a new instance of it back.
//
// Ownership: the device owns its cameras' buffers; fds and mappings it hands
// out are real (eventfds, memfd mappings) and released by close()/munmap().
// Thread-safe: tests may unplug from another thread while a read waits.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "io/format.h"
#include "live/clock.h"
#include "v4l2/pixel_converter.h"
#include "v4l2/v4l2_device.h"

namespace stfx::capture::v4l2 {

struct FakeCamera {
  std::string path = "/dev/video0";
  std::string card = "stfx fake camera";
  std::string driver = "stfx-fake";
  std::string bus = "platform:stfx-fake";
  std::vector<PixelCode> formats{PixelCode::Yuyv,  PixelCode::Mjpeg, PixelCode::Nv12,
                                 PixelCode::Rgb24, PixelCode::Bgr24, PixelCode::Grey};
  std::vector<Size2> sizes{{160, 120}, {320, 240}, {640, 480}, {1280, 720}};
  std::vector<int> rates{30, 15};  // frames per second offered at every size, the first the default
  std::uint32_t row_padding = 0;   // extra bytes at the end of each line of raw formats
  bool can_export = true;          // EXPBUF (DMABUF) supported
  int pattern_frames = 8;          // distinct frames of the moving pattern
  unsigned max_buffers = 8;
};

class FakeV4l2Device final : public DeviceLayer {
 public:
  // The colour of the block in every pattern frame's top-left corner, so a
  // test can tell a camera frame from a fallback frame.
  static constexpr std::uint8_t kSignature[3] = {230, 40, 40};
  // Pattern frame `index` (of `frames`) as packed RGB, width * height * 3 bytes.
  static void draw_pattern(int width, int height, int index, int frames, std::uint8_t* rgb);

  explicit FakeV4l2Device(Clock& clock);
  ~FakeV4l2Device() override;
  FakeV4l2Device(const FakeV4l2Device&) = delete;
  FakeV4l2Device& operator=(const FakeV4l2Device&) = delete;

  void add_camera(FakeCamera camera);
  void unplug(const std::string& path);
  void replug(const std::string& path);
  // A stalled camera: streaming, but no frames (poll times out).
  void stall(const std::string& path, bool stalled);

  struct Stats {
    int open_fds = 0;                // fds open on the device now
    int mappings = 0;                // buffers mmap()ed by clients now
    int buffers = 0;                 // buffers allocated now (all instances)
    std::uint64_t opens = 0;         // successful open() calls
    std::uint64_t failed_opens = 0;  // open() of a missing node
    std::uint64_t frames = 0;        // buffers dequeued with a frame
    std::uint64_t dropped = 0;       // frames the camera had no queued buffer for
    std::uint64_t polls = 0;
    std::uint64_t exists_checks = 0;
  };
  [[nodiscard]] Stats stats() const;

  int open(const std::string& path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* argument) override;
  int poll(struct pollfd* fds, nfds_t count, int timeout_ms) override;
  void* mmap(std::size_t length, int protection, int flags, int fd, off_t offset) override;
  int munmap(void* address, std::size_t length) override;
  bool exists(const std::string& path) override;
  std::vector<std::string> nodes() override;
  [[nodiscard]] std::string name() const override { return "fake V4L2 device"; }
  Clock& clock() override { return clock_; }

 private:
  struct Buffer;
  struct Instance;
  struct Camera;
  struct Handle;
  using Pattern = std::vector<std::vector<std::uint8_t>>;

  Camera* find(const std::string& path);
  Handle* handle_of(int fd);
  int do_ioctl(int fd, Handle& handle, unsigned long request, void* argument);
  void produce(Instance& instance, double now);
  void free_buffers(Instance& instance);
  std::shared_ptr<const Pattern> pattern_for(const Instance& instance);
  // Waits on the clock until `until` or until a camera changes state.
  void wait(std::unique_lock<std::mutex>& lock, double until);

  Clock& clock_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::unique_ptr<Camera>> cameras_;
  std::map<int, std::unique_ptr<Handle>> handles_;
  struct Mapping {
    std::size_t length = 0;
    const Instance* instance = nullptr;
  };
  std::map<void*, Mapping> mappings_;
  std::map<std::string, std::shared_ptr<const Pattern>> patterns_;
  Stats stats_;
};

}  // namespace stfx::capture::v4l2
