// v4l2: cameras, through a fake V4L2 device layer under the real source code:
// the spec, negotiation (valid / adjusted / invalid) and what is logged,
// every pixel format against the pattern the fake rendered, padded rows,
// the stall and unplug paths, busy devices, DMABUF export (and the EGL
// import it is for), the listing of `stfx devices`, and no allocation per
// frame.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "capture_fake_support.h"
#include "counting_new.h"
#include "live_source.h"
#include "sources.h"
#include "test_support.h"
#include "v4l2/pixel_converter.h"
#include "v4l2/v4l2_source.h"

namespace stfx {
namespace {

using capture::DmabufSource;
using capture::LiveSource;
using capture::PixelCode;
using capture::ReadStatus;
using capture::v4l2::FakeCamera;
using capture::v4l2::FakeV4l2Device;
using test::FakeRig;
using test::LogCapture;

std::unique_ptr<FrameSource> open_ok(const std::string& spec, const SourceOpenOptions& options = {}) {
  auto source = open_source(spec, options);
  EXPECT_TRUE(source) << spec << ": " << source.error().message;
  return source ? std::move(*source) : nullptr;
}

LiveSource& live(FrameSource& source) {
  auto* camera = dynamic_cast<LiveSource*>(&source);
  EXPECT_NE(camera, nullptr);
  return *camera;
}

// The pattern frame `index` at the given size, as RGB.
Frame reference(int width, int height, int index, int frames = 8) {
  Frame frame;
  frame.allocate(FrameFormat{width, height, ColourModel::Rgb});
  FakeV4l2Device::draw_pattern(width, height, index, frames, frame.planes[0].pixels.data());
  return frame;
}

double mean_difference(const Frame& a, const Frame& b, bool grey_b = false) {
  double sum = 0;
  const auto& pa = a.planes[0].pixels;
  const auto& pb = b.planes[0].pixels;
  for (std::size_t i = 0; i < pa.size(); i += 3) {
    if (grey_b) {
      const double luma = (77.0 * pb[i] + 150.0 * pb[i + 1] + 29.0 * pb[i + 2]) / 256.0;
      for (int c = 0; c < 3; ++c) sum += std::abs(pa[i + c] - luma);
    } else {
      for (int c = 0; c < 3; ++c) sum += std::abs(int{pa[i + c]} - int{pb[i + c]});
    }
  }
  return sum / static_cast<double>(pa.size());
}

// ---- the spec ----------------------------------------------------------

TEST(V4l2Spec, TakesItsParameters) {
  auto spec = parse_source_spec("v4l2:/dev/video2?size=1280x720&fps=30&format=mjpeg&buffers=3");
  ASSERT_TRUE(spec) << spec.error().message;
  auto options = capture::v4l2_source_options(*spec);
  ASSERT_TRUE(options) << options.error().message;
  EXPECT_EQ(options->path, "/dev/video2");
  EXPECT_EQ(options->size->width, 1280);
  EXPECT_EQ(*options->fps, 30.0);
  EXPECT_EQ(*options->format, PixelCode::Mjpeg);
  EXPECT_EQ(options->buffers, 3u);
  auto short_name = parse_source_spec("v4l2:video0");
  ASSERT_TRUE(short_name);
  EXPECT_EQ(capture::v4l2_source_options(*short_name)->path, "/dev/video0");
  EXPECT_TRUE(is_live_spec("v4l2:/dev/video0"));
  EXPECT_FALSE(is_live_spec("virtual:shapes"));
}

TEST(V4l2Spec, RefusesWhatItDoesNotTake) {
  for (const auto& [spec, expected] : std::vector<std::pair<std::string, std::string>>{
           {"v4l2:", "no device after 'v4l2:'"},
           {"v4l2:/dev/video0?format=h264", "format=h264 is not one of yuyv, nv12, mjpeg"},
           {"v4l2:/dev/video0?buffers=1", "buffers=1 is outside 2..16"},
           {"v4l2:/dev/video0?loop=1", "unknown parameter 'loop' for v4l2:"},
           {"v4l2:/dev/video0?size=10x10", "size=10x10 is outside"},
       }) {
    auto parsed = parse_source_spec(spec);
    ASSERT_FALSE(parsed) << spec;
    EXPECT_EQ(parsed.error().kind, ErrorKind::BadInput);
    EXPECT_NE(parsed.error().message.find(expected), std::string::npos) << parsed.error().message;
  }
}

// ---- formats -------------------------------------------------------------

struct FormatCase {
  const char* name;
  double tolerance;  // mean |difference| per channel from the rendered pattern
  bool grey;
};

class V4l2Formats : public testing::TestWithParam<FormatCase> {};

TEST_P(V4l2Formats, DeliversThePatternItWasGiven) {
  const FormatCase& c = GetParam();
  FakeRig rig;
  LogCapture log;
  auto source = open_ok(std::string("v4l2:/dev/video0?size=320x240&fps=30&format=") + c.name);
  ASSERT_TRUE(source);
  EXPECT_EQ(source->info().format, (FrameFormat{320, 240, ColourModel::Rgb}));
  EXPECT_TRUE(source->info().live);
  EXPECT_DOUBLE_EQ(source->info().fps, 30.0);
  EXPECT_NE(log.text().find("(valid)"), std::string::npos) << log.text();
  Frame frame;
  frame.allocate(source->info().format);
  std::vector<double> stamps;
  for (int k = 0; k < 10; ++k) {
    double timestamp = -1;
    auto got = source->next(frame, timestamp);
    ASSERT_TRUE(got && *got) << (got ? "ended" : got.error().message);
    stamps.push_back(timestamp);
    SCOPED_TRACE("frame " + std::to_string(k));
    EXPECT_TRUE(test::is_camera_frame(frame, c.grey));
    EXPECT_LT(mean_difference(frame, reference(320, 240, k % 8), c.grey), c.tolerance);
    // The moving bar: frame k is nearer its own pattern than the next one's.
    EXPECT_LT(mean_difference(frame, reference(320, 240, k % 8), c.grey),
              mean_difference(frame, reference(320, 240, (k + 4) % 8), c.grey));
  }
  // The camera's timestamps, from 0, one frame period apart.
  EXPECT_DOUBLE_EQ(stamps[0], 0.0);
  for (std::size_t k = 1; k < stamps.size(); ++k) EXPECT_NEAR(stamps[k] - stamps[k - 1], 1.0 / 30, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(EveryFormat, V4l2Formats,
                         testing::Values(FormatCase{"yuyv", 4.0, false}, FormatCase{"nv12", 5.0, false},
                                         FormatCase{"rgb24", 0.01, false}, FormatCase{"bgr24", 0.01, false},
                                         FormatCase{"grey", 3.0, true}, FormatCase{"mjpeg", 5.0, false}),
                         [](const testing::TestParamInfo<FormatCase>& param) { return std::string(param.param.name); });

TEST(V4l2Source, PaddedRowsAreRead) {
  FakeCamera camera;
  camera.row_padding = 96;
  FakeRig rig(camera);
  for (const char* format : {"yuyv", "nv12", "rgb24", "grey"}) {
    auto source = open_ok(std::string("v4l2:/dev/video0?size=160x120&format=") + format);
    ASSERT_TRUE(source);
    Frame frame;
    double timestamp = 0;
    ASSERT_TRUE(source->next(frame, timestamp));
    EXPECT_LT(mean_difference(frame, reference(160, 120, 0), std::string(format) == "grey"), 6.0) << format;
  }
}

// ---- negotiation -----------------------------------------------------------

TEST(V4l2Negotiation, AnAdjustedRequestIsLoggedAndScaled) {
  FakeRig rig;
  LogCapture log;
  auto source = open_ok("v4l2:/dev/video0?size=1000x700&fps=25&format=yuyv");
  ASSERT_TRUE(source);
  // The driver gives 1280x720 at 30 fps; the frames are the asked size.
  EXPECT_EQ(source->info().format, (FrameFormat{1000, 700, ColourModel::Rgb}));
  EXPECT_DOUBLE_EQ(source->info().fps, 30.0);
  const std::string text = log.text();
  EXPECT_NE(text.find("warning: v4l2:/dev/video0 \"stfx fake camera\": YUYV 1280x720 at 30 fps (adjusted: "
                      "1000x700 became 1280x720; 25 fps became 30)"),
            std::string::npos)
      << text;
  EXPECT_NE(source->info().description.find("scaled to 1000x700"), std::string::npos);
  Frame frame;
  double timestamp = 0;
  ASSERT_TRUE(source->next(frame, timestamp));
  EXPECT_TRUE(test::is_camera_frame(frame));
}

TEST(V4l2Negotiation, AFormatTheCameraLacksIsInvalid) {
  FakeCamera camera;
  camera.formats = {PixelCode::Yuyv, PixelCode::Grey};
  FakeRig rig(camera);
  auto source = open_source("v4l2:/dev/video0?format=mjpeg");
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().kind, ErrorKind::BadInput);
  EXPECT_EQ(source.error().message,
            "v4l2:/dev/video0: invalid: \"stfx fake camera\" does not offer MJPG (it offers YUYV, GREY)");
}

TEST(V4l2Negotiation, WithoutFormatTheCheapestConversionIsChosen) {
  FakeCamera camera;
  camera.formats = {PixelCode::Mjpeg, PixelCode::Grey, PixelCode::Nv12, PixelCode::Yuyv};
  FakeRig rig(camera);
  auto source = open_ok("v4l2:/dev/video0?size=640x480");
  ASSERT_TRUE(source);
  EXPECT_NE(source->info().description.find("YUYV 640x480"), std::string::npos) << source->info().description;
  FakeCamera only_jpeg;
  only_jpeg.path = "/dev/video1";
  only_jpeg.formats = {PixelCode::Mjpeg};
  rig.device->add_camera(only_jpeg);
  auto jpeg = open_ok("v4l2:/dev/video1");
  ASSERT_TRUE(jpeg);
  // No size asked: the driver's current one (its first).
  EXPECT_NE(jpeg->info().description.find("MJPG 160x120"), std::string::npos) << jpeg->info().description;
}

TEST(V4l2Negotiation, AMissingNodeIsAbsentAndABusyOneSaysSo) {
  FakeRig rig;
  bool absent = false;
  std::string negotiation;
  bool adjusted = false;
  auto options = capture::v4l2_source_options(*parse_source_spec("v4l2:/dev/video7"));
  auto missing = capture::open_v4l2(*options, {}, rig.device, absent, negotiation, adjusted);
  ASSERT_FALSE(missing);
  EXPECT_TRUE(absent);
  EXPECT_EQ(missing.error().message, "v4l2:/dev/video7: cannot open: ENOENT (No such file or directory)");

  auto first = open_ok("v4l2:/dev/video0");
  ASSERT_TRUE(first);
  auto second = open_source("v4l2:/dev/video0");
  ASSERT_FALSE(second);
  EXPECT_NE(second.error().message.find("busy (another program is streaming from it?)"), std::string::npos)
      << second.error().message;
}

// ---- faults at the device --------------------------------------------------

TEST(V4l2Faults, AStalledCameraTimesOutAfterTheDeadline) {
  FakeRig rig;
  auto source = open_ok("v4l2:/dev/video0?size=160x120&format=yuyv");
  ASSERT_TRUE(source);
  Frame frame;
  double timestamp = 0;
  std::string why;
  ASSERT_EQ(live(*source).read(frame, timestamp, 1.0, why), ReadStatus::Frame);
  rig.device->stall("/dev/video0", true);
  const double before = rig.clock.now();
  EXPECT_EQ(live(*source).read(frame, timestamp, 1.0, why), ReadStatus::Timeout);
  EXPECT_NEAR(rig.clock.now() - before, 1.0, 1e-6);  // poll waited its second
  EXPECT_EQ(why, "v4l2:/dev/video0: no frame within 1 s");
  auto error = source->next(frame, timestamp);
  ASSERT_FALSE(error);
  EXPECT_EQ(error.error().message, "v4l2:/dev/video0: no frame within 1 s");
  rig.device->stall("/dev/video0", false);
  EXPECT_EQ(live(*source).read(frame, timestamp, 1.0, why), ReadStatus::Frame);
}

TEST(V4l2Faults, AnUnpluggedCameraIsGoneAndLeavesNothingBehind) {
  FakeRig rig;
  const int fds_before = test::open_fd_count();
  {
    auto source = open_ok("v4l2:/dev/video0?size=160x120&format=mjpeg");
    ASSERT_TRUE(source);
    Frame frame;
    double timestamp = 0;
    std::string why;
    ASSERT_EQ(live(*source).read(frame, timestamp, 1.0, why), ReadStatus::Frame);
    EXPECT_EQ(rig.device->stats().open_fds, 1);
    EXPECT_EQ(rig.device->stats().mappings, 4);
    EXPECT_GT(test::open_fd_count(), fds_before);
    rig.device->unplug("/dev/video0");
    EXPECT_EQ(live(*source).read(frame, timestamp, 1.0, why), ReadStatus::Gone);
    EXPECT_NE(why.find("ENODEV"), std::string::npos) << why;
    EXPECT_FALSE(rig.device->exists("/dev/video0"));
    auto again = open_source("v4l2:/dev/video0");
    ASSERT_FALSE(again);
    EXPECT_NE(again.error().message.find("ENOENT"), std::string::npos);
  }
  // Closed through the error paths: no fd, mapping or buffer left.
  EXPECT_EQ(rig.device->stats().open_fds, 0);
  EXPECT_EQ(rig.device->stats().mappings, 0);
  EXPECT_EQ(rig.device->stats().buffers, 0);
  EXPECT_EQ(test::open_fd_count(), fds_before);
  rig.device->replug("/dev/video0");
  auto back = open_ok("v4l2:/dev/video0?size=160x120");
  ASSERT_TRUE(back);
  Frame frame;
  double timestamp = 0;
  EXPECT_TRUE(back->next(frame, timestamp));
}

TEST(V4l2Faults, CorruptFramesAreDroppedNotDelivered) {
  // error-every=2 through faulty: every second buffer comes back flagged.
  FakeRig rig;
  SourceOpenOptions options;
  options.clock = &rig.clock;
  auto source = open_ok("faulty:v4l2:/dev/video0?size=160x120&format=yuyv&error-every=2", options);
  ASSERT_TRUE(source);
  Frame frame;
  double timestamp = 0;
  std::vector<double> stamps;
  for (int k = 0; k < 6; ++k) {
    ASSERT_TRUE(source->next(frame, timestamp));
    stamps.push_back(timestamp);
  }
  // Frames 1, 3, 5 ... were dropped: the delivered ones are two periods apart.
  for (std::size_t k = 1; k < stamps.size(); ++k) EXPECT_NEAR(stamps[k] - stamps[k - 1], 2.0 / 30, 1e-5);
}

// ---- DMABUF ----------------------------------------------------------------

TEST(V4l2Dmabuf, ExportsTheBufferBehindEachFrame) {
  FakeRig rig;
  const int fds_before = test::open_fd_count();
  {
    auto source = open_ok("v4l2:/dev/video0?size=320x240&format=yuyv");
    ASSERT_TRUE(source);
    auto* dmabuf = dynamic_cast<DmabufSource*>(source.get());
    ASSERT_NE(dmabuf, nullptr);
    EXPECT_EQ(dmabuf->current_dmabuf(), nullptr);
    std::string why;
    ASSERT_TRUE(dmabuf->enable_dmabuf(why)) << why;
    // The node's fd, the fake driver's 4 buffers (memfds) and the 4 exports.
    EXPECT_EQ(test::open_fd_count(), fds_before + 1 + 4 + 4);
    Frame frame;
    double timestamp = 0;
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(source->next(frame, timestamp));
      const capture::DmabufFrame* current = dmabuf->current_dmabuf();
      ASSERT_NE(current, nullptr);
      EXPECT_EQ(current->drm_fourcc, 0x56595559u);  // 'YUYV'
      EXPECT_EQ(current->width, 320);
      EXPECT_EQ(current->plane_count, 1);
      EXPECT_EQ(current->planes[0].pitch, 640u);
      ASSERT_GE(fcntl(current->planes[0].fd, F_GETFD), 0);
      // The exported buffer holds the very frame delivered.
      const std::size_t bytes = 640u * 240u;
      void* mapped = mmap(nullptr, bytes, PROT_READ, MAP_SHARED, current->planes[0].fd, 0);
      ASSERT_NE(mapped, MAP_FAILED);
      auto converter = capture::PixelConverter::create({PixelCode::Yuyv, 320, 240, 640}, 320, 240, "test");
      ASSERT_TRUE(converter);
      Frame from_dmabuf;
      std::string problem;
      ASSERT_TRUE(converter->convert(static_cast<const std::uint8_t*>(mapped), bytes, from_dmabuf, problem));
      munmap(mapped, bytes);
      EXPECT_EQ(from_dmabuf.planes[0].pixels, frame.planes[0].pixels) << "frame " << k;
    }
  }
  EXPECT_EQ(test::open_fd_count(), fds_before);
}

TEST(V4l2Dmabuf, WithoutExportTheCopyIsUsedAndTheReasonGiven) {
  FakeCamera camera;
  camera.can_export = false;
  FakeRig rig(camera);
  auto source = open_ok("v4l2:/dev/video0?size=160x120&format=nv12");
  ASSERT_TRUE(source);
  std::string why;
  EXPECT_FALSE(dynamic_cast<DmabufSource&>(*source).enable_dmabuf(why));
  EXPECT_EQ(why, "v4l2:/dev/video0: VIDIOC_EXPBUF: ENOTTY (Inappropriate ioctl for device); frames are copied");
  source.reset();  // one client at a time
  auto jpeg = open_ok("v4l2:/dev/video0?format=mjpeg");
  ASSERT_TRUE(jpeg);
  EXPECT_FALSE(dynamic_cast<DmabufSource&>(*jpeg).enable_dmabuf(why));
  EXPECT_NE(why.find("MJPEG frames are compressed"), std::string::npos);
  Frame frame;
  double timestamp = 0;
  EXPECT_TRUE(jpeg->next(frame, timestamp));  // the copy path works regardless
}

// The driver's own import of these buffers (EGL_EXT_image_dma_buf_import) is
// tested in gles_dmabuf_test.cpp (GlesDmabufDriver), where they are made real
// DMABUFs through /dev/udmabuf and compared with the copy path.

// ---- stfx devices ----------------------------------------------------------

TEST(V4l2Devices, ListsEveryNodeWithItsFormats) {
  FakeCamera second;
  second.path = "/dev/video2";
  second.card = "second camera";
  second.formats = {PixelCode::Mjpeg};
  second.sizes = {{1920, 1080}};
  second.rates = {30};
  FakeRig rig;
  rig.device->add_camera(second);
  const auto devices = capture::list_v4l2_devices(*rig.device);
  ASSERT_EQ(devices.size(), 2u);
  EXPECT_TRUE(devices[0].capture);
  EXPECT_EQ(devices[0].formats.size(), 6u);
  const std::string text = capture::describe_v4l2_devices(devices);
  EXPECT_NE(text.find("v4l2:/dev/video0  \"stfx fake camera\" (stfx-fake, platform:stfx-fake)\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("  format=yuyv (YUYV): 160x120 @ 30/15, 320x240 @ 30/15, 640x480 @ 30/15, 1280x720 @ 30/15\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("v4l2:/dev/video2  \"second camera\""), std::string::npos) << text;
  EXPECT_NE(text.find("  format=mjpeg (MJPG, Motion-JPEG): 1920x1080 @ 30\n"), std::string::npos) << text;
  EXPECT_EQ(rig.device->stats().open_fds, 0);
  rig.device->unplug("/dev/video2");
  EXPECT_EQ(capture::list_v4l2_devices(*rig.device).size(), 1u);
}

TEST(V4l2Devices, TheCommandRunsWithoutCameras) {
  const auto result = test::run_stfx("devices");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("v4l2: no /dev/video* nodes"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("libcamera: "), std::string::npos) << result.output;
}

// ---- cost ------------------------------------------------------------------

TEST(V4l2Allocation, ReadingAllocatesNothingPerFrame) {
  FakeRig rig;
  for (const char* format : {"yuyv", "mjpeg", "nv12"}) {
    auto source = open_ok(std::string("v4l2:/dev/video0?size=320x240&format=") + format);
    ASSERT_TRUE(source);
    Frame frame;
    frame.allocate(source->info().format);
    double timestamp = 0;
    ASSERT_TRUE(source->next(frame, timestamp));
    const long before = g_allocations.load();
    for (int k = 0; k < 20; ++k) ASSERT_TRUE(source->next(frame, timestamp));
    EXPECT_EQ(g_allocations.load() - before, 0) << format;
  }
}

}  // namespace
}  // namespace stfx
