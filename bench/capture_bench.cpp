// Per-frame cost of the camera capture path at 1280x720: the real V4L2
// source (DQBUF, conversion to RGB, QBUF) over the fake device layer, for
// each pixel format; the same with scaling to 640x360; the fake device's own
// part (the copy into the buffer a camera's DMA would make, measured alone so
// it can be subtracted); and the supervisor on top. A virtual clock makes
// every frame due at once, so what is measured is CPU time, not waiting.
//
//   build/bin/capture_bench [--benchmark_filter=Yuyv]
#include <benchmark/benchmark.h>
#include <linux/videodev2.h>
#include <spdlog/spdlog.h>

#include <fcntl.h>
#include <sys/mman.h>

#include <memory>
#include <string>
#include <vector>

#include "live/clock.h"
#include "sources.h"
#include "v4l2/fake_device.h"
#include "v4l2/v4l2_device.h"

namespace {

using stfx::capture::v4l2::FakeCamera;
using stfx::capture::v4l2::FakeV4l2Device;

const char* const kFormats[] = {"yuyv", "nv12", "mjpeg", "rgb24", "bgr24", "grey"};

struct Rig {
  Rig() : device(std::make_shared<FakeV4l2Device>(clock)), guard(device) {
    spdlog::set_level(spdlog::level::warn);
    device->add_camera(FakeCamera{});
  }
  stfx::VirtualClock clock;
  std::shared_ptr<FakeV4l2Device> device;
  stfx::capture::v4l2::ScopedDeviceLayer guard;
};

void run_source(benchmark::State& state, const std::string& spec, bool supervised) {
  Rig rig;
  stfx::SourceOpenOptions options;
  options.clock = &rig.clock;
  auto source = supervised ? stfx::open_supervised_source(spec, "", options) : stfx::open_source(spec, options);
  if (!source) {
    state.SkipWithError(source.error().message.c_str());
    return;
  }
  stfx::Frame frame;
  frame.allocate((*source)->info().format);
  double timestamp = 0;
  for (auto _ : state) {
    auto got = (*source)->next(frame, timestamp);
    if (!got || !*got) {
      state.SkipWithError("the source failed");
      break;
    }
    benchmark::DoNotOptimize(frame.planes[0].pixels.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel((*source)->info().description);
}

void BM_V4l2Capture(benchmark::State& state) {
  const std::string format = kFormats[state.range(0)];
  run_source(state, "v4l2:/dev/video0?size=1280x720&fps=30&format=" + format, false);
}
BENCHMARK(BM_V4l2Capture)->DenseRange(0, 5)->Unit(benchmark::kMillisecond);

// 1280x720 captured, delivered at 640x360 (one swscale pass for raw formats;
// decode, then scale for MJPEG).
void BM_V4l2CaptureScaled(benchmark::State& state) {
  const std::string format = kFormats[state.range(0)];
  Rig rig;
  stfx::SourceOpenOptions options;
  options.clock = &rig.clock;
  options.size = std::make_pair(640, 360);
  auto source = stfx::open_source("v4l2:/dev/video0?size=1280x720&fps=30&format=" + format, options);
  if (!source) {
    state.SkipWithError(source.error().message.c_str());
    return;
  }
  stfx::Frame frame;
  double timestamp = 0;
  for (auto _ : state) {
    if (!(*source)->next(frame, timestamp)) {
      state.SkipWithError("the source failed");
      break;
    }
    benchmark::DoNotOptimize(frame.planes[0].pixels.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel((*source)->info().description);
}
BENCHMARK(BM_V4l2CaptureScaled)->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond);

// The supervisor around the camera (healthy: its overhead per frame).
void BM_SupervisedCapture(benchmark::State& state) {
  run_source(state, "v4l2:/dev/video0?size=1280x720&fps=30&format=yuyv", true);
}
BENCHMARK(BM_SupervisedCapture)->Unit(benchmark::kMillisecond);

// The fake device alone: DQBUF (its copy of the frame into the buffer) and
// QBUF, no conversion; subtract it from BM_V4l2Capture for the source's cost.
void BM_FakeDeviceOnly(benchmark::State& state) {
  const std::string format = kFormats[state.range(0)];
  Rig rig;
  const int fd = rig.device->open("/dev/video0", O_RDWR | O_NONBLOCK);
  v4l2_format f{};
  f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  const std::uint32_t fourccs[] = {V4L2_PIX_FMT_YUYV,  V4L2_PIX_FMT_NV12,  V4L2_PIX_FMT_MJPEG,
                                   V4L2_PIX_FMT_RGB24, V4L2_PIX_FMT_BGR24, V4L2_PIX_FMT_GREY};
  f.fmt.pix.pixelformat = fourccs[state.range(0)];
  f.fmt.pix.width = 1280;
  f.fmt.pix.height = 720;
  v4l2_requestbuffers request{};
  request.count = 4;
  request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  request.memory = V4L2_MEMORY_MMAP;
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (rig.device->ioctl(fd, VIDIOC_S_FMT, &f) != 0 || rig.device->ioctl(fd, VIDIOC_REQBUFS, &request) != 0) {
    state.SkipWithError("the fake refused the format");
    return;
  }
  for (std::uint32_t k = 0; k < request.count; ++k) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    buffer.index = k;
    rig.device->ioctl(fd, VIDIOC_QBUF, &buffer);
  }
  rig.device->ioctl(fd, VIDIOC_STREAMON, &type);
  for (auto _ : state) {
    rig.clock.advance_to(rig.clock.now() + 1.0 / 30);
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    if (rig.device->ioctl(fd, VIDIOC_DQBUF, &buffer) != 0) {
      state.SkipWithError("no frame");
      break;
    }
    rig.device->ioctl(fd, VIDIOC_QBUF, &buffer);
  }
  rig.device->close(fd);
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(format);
}
BENCHMARK(BM_FakeDeviceOnly)->DenseRange(0, 5)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
