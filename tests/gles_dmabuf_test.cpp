// Zero-copy camera frames on the GLES renderer: a V4L2 buffer exported as
// DMABUF (the fake device under the real V4L2 source) imported into the ring
// by push_dmabuf() must give exactly what the copy path (push() of the RGB
// frame) gives, for every raw pixel format, with padded rows, across the
// ring's wrap and the camera's buffer reuse; what cannot be imported is
// refused without touching the volume; and the run loop hands camera frames
// to the device as DMABUF, fallback frames as copies, with the same output.
//
// This EGL (Mesa llvmpipe) cannot import DMABUF, so the driver's part (reading
// the buffer, converting YUV) is played by tests/fake_dmabuf_importer.h; the
// rest (the external-image shader pass, the ring layer, the order, the cache
// per buffer, the run loop) is the real code. Skipped, with the reason, where
// there is no EGL at all.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/udmabuf.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "capture_fake_support.h"
#include "control/config.h"
#include "control/run_loop.h"
#include "counting_new.h"
#include "fake_dmabuf_importer.h"
#include "geometry/plane.h"
#include "gles/gles_renderer.h"
#include "live/clock.h"
#include "renderer_table.h"
#include "run_support.h"
#include "sources.h"
#include "test_support.h"

namespace stfx {
namespace {

using capture::PixelCode;
using capture::v4l2::FakeCamera;

gles::DmabufImporterFactory copy_only() {
  return []() -> Result<std::unique_ptr<gles::DmabufImporter>> { return bad_input("the test wants the copy path"); };
}

std::unique_ptr<Renderer> open_or_skip(gles::DmabufImporterFactory importer, std::string& why) {
  auto gles = open_gles_renderer(std::move(importer));
  if (!gles) {
    why = gles.error().message;
    return nullptr;
  }
  return std::move(gles.value());
}

// Frame t of a renderer's volume (in time order), by nearest resampling.
std::vector<std::uint8_t> layer(Renderer& renderer, int width, int height, int t) {
  Image out;
  out.allocate({width, height, 3});
  SampleSettings settings;
  settings.interpolation = Interpolation::Nearest;
  auto done =
      renderer.resample(plane_from_axes({-0.5, -0.5, static_cast<double>(t)}, {1, 0, 0}, {0, 1, 0}), settings, out);
  EXPECT_TRUE(done) << done.error().message;
  return out.pixels;
}

// A fake camera (the fake V4L2 device under the real source) streaming with
// DMABUF export on.
struct ExportingCamera {
  explicit ExportingCamera(const std::string& spec = "v4l2:/dev/video0?size=160x120&format=yuyv",
                           FakeCamera camera = {})
      : rig(std::move(camera)) {
    auto opened = open_source(spec);
    EXPECT_TRUE(opened) << spec << ": " << opened.error().message;
    if (!opened) return;
    source = std::move(opened.value());
    exporting = dynamic_cast<DmabufSource*>(source.get());
    std::string why;
    EXPECT_TRUE(exporting != nullptr && exporting->enable_dmabuf(why)) << why;
  }
  [[nodiscard]] bool ready() const { return exporting != nullptr; }
  // Reads the next frame (into `frame`); its buffer's descriptors, or nullptr.
  const DmabufFrame* next() {
    double timestamp = 0;
    auto more = source->next(frame, timestamp);
    return more && *more ? exporting->current_dmabuf() : nullptr;
  }

  test::FakeRig rig;
  std::unique_ptr<FrameSource> source;
  DmabufSource* exporting = nullptr;
  Frame frame;
};

struct FormatCase {
  const char* name;
  std::uint32_t row_padding;
};

void PrintTo(const FormatCase& c, std::ostream* os) {
  *os << c.name << " with " << c.row_padding << " bytes of row padding";
}

class GlesDmabuf : public ::testing::TestWithParam<FormatCase> {};

TEST_P(GlesDmabuf, ImportedCameraFramesEqualTheCopiedOnes) {
  test::FakeDmabufImporter::Counts counts;
  std::string why;
  auto imported = open_or_skip(test::FakeDmabufImporter::factory(&counts), why);
  if (!imported) GTEST_SKIP() << "no GLES renderer here: " << why;
  auto copied = open_or_skip(copy_only(), why);
  ASSERT_TRUE(copied) << why;
  ASSERT_TRUE(imported->accepts_dmabuf(why)) << why;
  EXPECT_NE(why.find("the test's DMABUF stand-in"), std::string::npos) << why;
  EXPECT_FALSE(copied->accepts_dmabuf(why));
  EXPECT_NE(why.find("the test wants the copy path"), std::string::npos) << why;

  FakeCamera fake;
  fake.row_padding = GetParam().row_padding;
  ExportingCamera camera(std::string("v4l2:/dev/video0?size=160x120&format=") + GetParam().name, fake);
  ASSERT_TRUE(camera.ready());

  const int w = 160, h = 120, capacity = 5;
  ASSERT_TRUE(imported->allocate({w, h, 3}, capacity));
  ASSERT_TRUE(copied->allocate({w, h, 3}, capacity));
  // 11 frames: the ring (5) wraps twice, the camera's 4 buffers come round
  // again with new pictures (the pattern has 8), so a stale import would show.
  for (int k = 0; k < 11; ++k) {
    const DmabufFrame* dmabuf = camera.next();
    ASSERT_NE(dmabuf, nullptr);
    auto pushed = imported->push_dmabuf(*dmabuf);
    ASSERT_TRUE(pushed) << pushed.error().message;
    ASSERT_TRUE(copied->push(camera.frame.planes[0].pixels.data()));
    ASSERT_EQ(imported->depth(), copied->depth());
    for (int t = 0; t < imported->depth(); ++t) {
      ASSERT_EQ(layer(*imported, w, h, t), layer(*copied, w, h, t)) << "after frame " << k << ", layer " << t;
    }
  }
  EXPECT_EQ(counts.calls, 11);
  EXPECT_EQ(counts.imports, 4) << "one import per camera buffer, then the cache";
}

INSTANTIATE_TEST_SUITE_P(
    Formats, GlesDmabuf,
    ::testing::Values(FormatCase{"yuyv", 0}, FormatCase{"nv12", 0}, FormatCase{"grey", 0}, FormatCase{"rgb24", 0},
                      FormatCase{"bgr24", 0}, FormatCase{"yuyv", 16}, FormatCase{"rgb24", 12}),
    [](const auto& param_info) {
      return std::string(param_info.param.name) +
             (param_info.param.row_padding != 0 ? "_padded" + std::to_string(param_info.param.row_padding) : "");
    });

// Once each camera buffer is imported, a frame costs the renderer no heap
// allocation (the import cache is a fixed array; counted with a replaced
// operator new, so the C driver's own mallocs are not in the count).
TEST(GlesDmabufSteadyState, PushingImportedFramesAllocatesNothing) {
  std::string why;
  auto gles = open_or_skip(test::FakeDmabufImporter::factory(), why);
  if (!gles) GTEST_SKIP() << "no GLES renderer here: " << why;
  ExportingCamera camera;
  ASSERT_TRUE(camera.ready());
  ASSERT_TRUE(gles->allocate({160, 120, 3}, 6));
  for (int k = 0; k < 4; ++k) {  // every buffer once: the imports
    const DmabufFrame* dmabuf = camera.next();
    ASSERT_NE(dmabuf, nullptr);
    ASSERT_TRUE(gles->push_dmabuf(*dmabuf));
  }
  std::vector<DmabufFrame> buffers;  // the four buffers' descriptors, replayed below
  buffers.reserve(4);
  for (int k = 0; k < 4; ++k) {
    const DmabufFrame* dmabuf = camera.next();
    ASSERT_NE(dmabuf, nullptr);
    buffers.push_back(*dmabuf);
  }
  const long before = g_allocations.load();
  bool all_pushed = true;
  for (int k = 0; k < 24; ++k) all_pushed = gles->push_dmabuf(buffers[static_cast<std::size_t>(k % 4)]) && all_pushed;
  const long allocated = g_allocations.load() - before;
  EXPECT_TRUE(all_pushed);
  EXPECT_EQ(allocated, 0);
  EXPECT_EQ(gles->depth(), 6);
}

TEST(GlesDmabufRefusal, WhatCannotBeImportedLeavesTheVolumeAlone) {
  std::string why;
  auto gles = open_or_skip(test::FakeDmabufImporter::factory(), why);
  if (!gles) GTEST_SKIP() << "no GLES renderer here: " << why;
  ExportingCamera camera;
  ASSERT_TRUE(camera.ready());
  const DmabufFrame* first = camera.next();
  ASSERT_NE(first, nullptr);
  const DmabufFrame dmabuf = *first;

  EXPECT_FALSE(gles->push_dmabuf(dmabuf));  // before allocate
  ASSERT_TRUE(gles->allocate({80, 60, 3}, 4));
  auto scaled = gles->push_dmabuf(dmabuf);
  ASSERT_FALSE(scaled);
  EXPECT_EQ(scaled.error().message,
            "gles renderer: the camera's 160x120 buffers differ from the volume's 80x60 frames (scaled on the CPU, "
            "so they are copied)");
  DmabufFrame unknown = dmabuf;
  unknown.drm_fourcc = drm_fourcc('X', 'R', '2', '4');
  ASSERT_TRUE(gles->allocate({160, 120, 3}, 4));
  EXPECT_FALSE(gles->push_dmabuf(unknown));
  EXPECT_EQ(gles->depth(), 0);
  ASSERT_TRUE(gles->allocate({160, 120, 1}, 4));
  auto grey = gles->push_dmabuf(dmabuf);
  ASSERT_FALSE(grey);
  EXPECT_EQ(grey.error().message, "gles renderer: camera frames import into RGB volumes only");
  EXPECT_EQ(gles->depth(), 0);
}

// The real importer: on this machine's EGL the extension is missing and the
// reason says so; where it is there, a memfd (not a DMABUF) must be refused
// by the driver without advancing the ring.
TEST(GlesDmabufRefusal, TheEglImporterSaysWhyOrRefusesANonDmabuf) {
  std::string why;
  auto gles = open_or_skip({}, why);
  if (!gles) GTEST_SKIP() << "no GLES renderer here: " << why;
  if (!gles->accepts_dmabuf(why)) {
    EXPECT_TRUE(why.find("EGL_EXT_image_dma_buf_import") != std::string::npos ||
                why.find("GL_OES_EGL_image_external_essl3") != std::string::npos)
        << why;
    return;
  }
  ExportingCamera camera;
  ASSERT_TRUE(camera.ready());
  const DmabufFrame* dmabuf = camera.next();
  ASSERT_NE(dmabuf, nullptr);
  ASSERT_TRUE(gles->allocate({160, 120, 3}, 4));
  EXPECT_FALSE(gles->push_dmabuf(*dmabuf));
  EXPECT_EQ(gles->depth(), 0);
}

// ---- the driver's own import --------------------------------------------

// A descriptor closed when the test leaves, however it leaves.
class OwnedFd {
 public:
  explicit OwnedFd(int fd) : fd_(fd) {}
  OwnedFd(const OwnedFd&) = delete;
  OwnedFd& operator=(const OwnedFd&) = delete;
  ~OwnedFd() {
    if (fd_ >= 0) close(fd_);
  }
  [[nodiscard]] int get() const { return fd_; }

 private:
  int fd_;
};

// A camera buffer as a real DMABUF: the bytes in a sealed memfd that
// /dev/udmabuf turns into a dma-buf, as a driver's export would be.
class Udmabuf {
 public:
  Udmabuf(int device, const std::uint8_t* bytes, std::size_t size) {
    const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
    const std::size_t rounded = (size + page - 1) / page * page;
    memfd_ = memfd_create("stfx-test-udmabuf", MFD_CLOEXEC | MFD_ALLOW_SEALING);
    if (memfd_ < 0 || ftruncate(memfd_, static_cast<off_t>(rounded)) != 0 ||
        pwrite(memfd_, bytes, size, 0) != static_cast<ssize_t>(size) ||
        fcntl(memfd_, F_ADD_SEALS, F_SEAL_SHRINK) != 0) {
      problem_ = std::string("memfd: ") + std::strerror(errno);
      return;
    }
    udmabuf_create create{};
    create.memfd = static_cast<std::uint32_t>(memfd_);
    create.flags = UDMABUF_FLAGS_CLOEXEC;
    create.size = rounded;
    fd_ = ioctl(device, UDMABUF_CREATE, &create);
    if (fd_ < 0) problem_ = std::string("UDMABUF_CREATE: ") + std::strerror(errno);
  }
  Udmabuf(const Udmabuf&) = delete;
  Udmabuf& operator=(const Udmabuf&) = delete;
  ~Udmabuf() {
    if (fd_ >= 0) close(fd_);
    if (memfd_ >= 0) close(memfd_);
  }
  [[nodiscard]] int fd() const { return fd_; }
  [[nodiscard]] const std::string& problem() const { return problem_; }

 private:
  int memfd_ = -1;
  int fd_ = -1;
  std::string problem_;
};

// The fake camera's buffer behind `frame` (a memfd), copied whole.
std::vector<std::uint8_t> buffer_bytes(const DmabufFrame& frame) {
  struct stat info {};
  if (fstat(frame.planes[0].fd, &info) != 0 || info.st_size <= 0) return {};
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(info.st_size));
  if (pread(frame.planes[0].fd, bytes.data(), bytes.size(), 0) != info.st_size) return {};
  return bytes;
}

double mean_difference(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  if (a.size() != b.size() || a.empty()) return 255;
  double sum = 0;
  for (std::size_t k = 0; k < a.size(); ++k) sum += std::abs(int{a[k]} - int{b[k]});
  return sum / static_cast<double>(a.size());
}

class GlesDmabufDriver : public ::testing::TestWithParam<FormatCase> {};

// Where the driver imports (EGL_EXT_image_dma_buf_import with
// GL_OES_EGL_image_external_essl3) and the kernel has /dev/udmabuf, the real
// importer takes each camera frame as a true DMABUF and the volume equals the
// copy path's: byte for byte for RGB and grey, and within the driver's own
// YUV conversion for YUYV and NV12. Elsewhere it skips, naming what is
// missing (this VM: llvmpipe has no import, and there is no /dev/udmabuf);
// the import pass itself runs everywhere with the stand-in above.
TEST_P(GlesDmabufDriver, TheDriversImportEqualsTheCopyPath) {
  std::string why;
  auto imported = open_or_skip({}, why);
  if (!imported) GTEST_SKIP() << "no GLES renderer here: " << why;
  if (!imported->accepts_dmabuf(why)) GTEST_SKIP() << "this EGL cannot import DMABUF: " << why;
  const OwnedFd udmabuf(open("/dev/udmabuf", O_RDWR | O_CLOEXEC));
  const int device = udmabuf.get();
  if (device < 0)
    GTEST_SKIP() << "/dev/udmabuf: " << std::strerror(errno) << " (modprobe udmabuf): no DMABUF to import";
  auto copied = open_or_skip(copy_only(), why);
  ASSERT_TRUE(copied) << why;

  FakeCamera fake;
  fake.row_padding = GetParam().row_padding;
  ExportingCamera camera(std::string("v4l2:/dev/video0?size=160x120&format=") + GetParam().name, fake);
  ASSERT_TRUE(camera.ready());
  const int w = 160, h = 120, capacity = 5;
  ASSERT_TRUE(imported->allocate({w, h, 3}, capacity));
  ASSERT_TRUE(copied->allocate({w, h, 3}, capacity));
  const bool exact = GetParam().name != std::string("yuyv") && GetParam().name != std::string("nv12");
  for (int k = 0; k < 7; ++k) {
    const DmabufFrame* from_camera = camera.next();
    ASSERT_NE(from_camera, nullptr);
    const std::vector<std::uint8_t> bytes = buffer_bytes(*from_camera);
    ASSERT_FALSE(bytes.empty());
    Udmabuf buffer(device, bytes.data(), bytes.size());
    ASSERT_GE(buffer.fd(), 0) << buffer.problem();
    DmabufFrame real = *from_camera;
    for (int p = 0; p < real.plane_count; ++p) real.planes[static_cast<std::size_t>(p)].fd = buffer.fd();
    real.buffer_id = next_dmabuf_buffer_id();
    auto pushed = imported->push_dmabuf(real);
    ASSERT_TRUE(pushed) << pushed.error().message;
    ASSERT_TRUE(copied->push(camera.frame.planes[0].pixels.data()));
    for (int t = 0; t < imported->depth(); ++t) {
      const auto a = layer(*imported, w, h, t);
      const auto b = layer(*copied, w, h, t);
      if (exact) {
        ASSERT_EQ(a, b) << "after frame " << k << ", layer " << t;
      } else {
        ASSERT_LT(mean_difference(a, b), 3.0) << "after frame " << k << ", layer " << t;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, GlesDmabufDriver,
                         ::testing::Values(FormatCase{"yuyv", 0}, FormatCase{"nv12", 0}, FormatCase{"grey", 0},
                                           FormatCase{"rgb24", 0}, FormatCase{"bgr24", 0}, FormatCase{"rgb24", 12}),
                         [](const auto& param_info) {
                           return std::string(param_info.param.name) +
                                  (param_info.param.row_padding != 0
                                       ? "_padded" + std::to_string(param_info.param.row_padding)
                                       : "");
                         });

// ---- the run loop -------------------------------------------------------

struct LoopResult {
  std::vector<std::vector<std::uint8_t>> frames;
  RunStats stats;
};

// `frames` of a slit-scan from a supervised fake camera through `device`;
// `unplug_at`: the camera goes away after that many frames (the fallback
// plays) and is plugged in again at `replug_at`.
LoopResult run_camera(Renderer& device, int frames = 40, int unplug_at = -1, int replug_at = -1) {
  LoopResult result;
  auto config = parse_config(R"(
[buffer]
frames = 12
[[scene]]
effect = "time-map"
[scene.time_map]
generator = "slit-scan"
slit_width = 4
depth = 11
)",
                             "piece.toml");
  EXPECT_TRUE(config) << config.error().message;
  if (!config) return result;
  test::FakeRig rig;
  SourceOpenOptions open_options;
  open_options.clock = &rig.clock;
  auto source = open_supervised_source("v4l2:/dev/video0?size=160x120&format=nv12", "virtual:noise", open_options);
  EXPECT_TRUE(source) << source.error().message;
  if (!source) return result;
  test::CopySink sink;
  RunOptions options;
  options.max_frames = frames;
  options.watch_config = false;
  options.quiet = true;
  options.renderer = &device;
  options.after_frame = [&](std::int64_t index) {
    if (index + 1 == unplug_at) rig.device->unplug("/dev/video0");
    if (index + 1 == replug_at) rig.device->replug("/dev/video0");
  };
  auto stats = run_piece(*config, *source.value(), sink, rig.clock, test::no_presence, options);
  EXPECT_TRUE(stats) << stats.error().message;
  if (stats) result.stats = *stats;
  result.frames = std::move(sink.frames);
  return result;
}

TEST(RunLoopDmabuf, CameraFramesReachTheDeviceWithoutACopy) {
  std::string why;
  auto imported = open_or_skip(test::FakeDmabufImporter::factory(), why);
  if (!imported) GTEST_SKIP() << "no GLES renderer here: " << why;
  auto copied = open_or_skip(copy_only(), why);
  ASSERT_TRUE(copied) << why;
  test::LogCapture log;
  const LoopResult zero_copy = run_camera(*imported);
  EXPECT_EQ(log.count("gles renderer: camera frames are imported with the test's DMABUF stand-in"), 1) << log.text();
  log.clear();
  const LoopResult copy = run_camera(*copied);
  EXPECT_EQ(log.count("camera frames are copied: gles renderer: no DMABUF import: the test wants the copy path"), 1)
      << log.text();
  ASSERT_EQ(zero_copy.frames.size(), 40U);
  EXPECT_EQ(zero_copy.frames, copy.frames);
  // Every frame but the first: that one fills the device from the buffer.
  EXPECT_EQ(zero_copy.stats.imported, 39);
  EXPECT_EQ(copy.stats.imported, 0);
}

TEST(RunLoopDmabuf, FallbackFramesAreCopiedAndTheCameraImportsAgainWhenBack) {
  std::string why;
  auto imported = open_or_skip(test::FakeDmabufImporter::factory(), why);
  if (!imported) GTEST_SKIP() << "no GLES renderer here: " << why;
  auto copied = open_or_skip(copy_only(), why);
  ASSERT_TRUE(copied) << why;
  const LoopResult zero_copy = run_camera(*imported, 90, 10, 30);
  const LoopResult copy = run_camera(*copied, 90, 10, 30);
  ASSERT_EQ(zero_copy.frames.size(), 90U);
  EXPECT_EQ(zero_copy.frames, copy.frames);
  // Frames 2-10 from the camera, then the fallback's (copied), then the
  // camera's again once it is back (within about two seconds: 60 frames).
  EXPECT_GT(zero_copy.stats.imported, 9 + 10) << "imports resume when the camera is back";
  EXPECT_LT(zero_copy.stats.imported, 89 - 20) << "the fallback's frames cannot have been imported";
}

}  // namespace
}  // namespace stfx
