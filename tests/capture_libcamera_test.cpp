// libcamera: the spec in every build; with libcamera built in: the camera
// manager starts (within its deadline), an unknown camera is a one-line
// error naming the cameras there are, the supervisor waits for a camera
// that is not there, and a camera streams when this machine has one
// (skipped, with the reason, when it has none).
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "libcamera/libcamera_options.h"
#include "libcamera/libcamera_source.h"
#include "live/clock.h"
#include "sources.h"
#include "supervisor.h"
#include "test_support.h"

namespace stfx {
namespace {

#define SKIP_WITHOUT_LIBCAMERA()                                         \
  do {                                                                   \
    std::string why_not;                                                 \
    if (!capture::libcamera_available(why_not)) GTEST_SKIP() << why_not; \
  } while (false)

TEST(LibcameraSpec, ParsesInEveryBuild) {
  auto spec = parse_source_spec("libcamera:/base/soc/i2c0mux/i2c@1/imx219@10?size=1280x720&fps=30&format=nv12");
  ASSERT_TRUE(spec) << spec.error().message;
  auto options = capture::libcamera_source_options(*spec);
  ASSERT_TRUE(options) << options.error().message;
  EXPECT_EQ(options->id, "/base/soc/i2c0mux/i2c@1/imx219@10");
  EXPECT_EQ(options->size->width, 1280);
  EXPECT_EQ(*options->format, capture::PixelCode::Nv12);
  EXPECT_TRUE(is_live_spec("libcamera:0"));
  for (const auto& [bad, expected] : std::vector<std::pair<std::string, std::string>>{
           {"libcamera:", "no camera after 'libcamera:'"},
           {"libcamera:0?format=h264", "format=h264 is not one of"},
           {"libcamera:0?buffers=4", "unknown parameter 'buffers' for libcamera:"},
       }) {
    auto parsed = parse_source_spec(bad);
    ASSERT_FALSE(parsed) << bad;
    EXPECT_NE(parsed.error().message.find(expected), std::string::npos) << parsed.error().message;
  }
}

TEST(Libcamera, TheManagerStartsWithinItsDeadline) {
  SKIP_WITHOUT_LIBCAMERA();
  const auto start = std::chrono::steady_clock::now();
  auto cameras = capture::list_libcamera_cameras();
  ASSERT_TRUE(cameras) << cameras.error().message;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  // A second listing reuses the running manager (libcamera allows one).
  auto again = capture::list_libcamera_cameras();
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->size(), cameras->size());
}

TEST(Libcamera, AnUnknownCameraIsAOneLineErrorListingTheCameras) {
  SKIP_WITHOUT_LIBCAMERA();
  auto cameras = capture::list_libcamera_cameras();
  ASSERT_TRUE(cameras);
  auto source = open_source("libcamera:no-such-camera");
  ASSERT_FALSE(source);
  const std::string& message = source.error().message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  if (cameras->empty()) {
    EXPECT_EQ(message.rfind("libcamera:no-such-camera: no camera \"no-such-camera\" (libcamera v", 0), 0u) << message;
    EXPECT_NE(message.find(" sees no cameras)"), std::string::npos) << message;
  } else {
    EXPECT_NE(message.find("(cameras: 0: " + cameras->front().id), std::string::npos) << message;
  }
}

TEST(Libcamera, TheSupervisorWaitsForACameraThatIsNotThere) {
  SKIP_WITHOUT_LIBCAMERA();
  VirtualClock clock;
  SourceOpenOptions options;
  options.clock = &clock;
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  auto source = open_supervised_source("libcamera:no-such-camera?size=160x120", "virtual:noise", options);
  const std::string logged = testing::internal::GetCapturedStdout() + testing::internal::GetCapturedStderr();
  ASSERT_TRUE(source) << source.error().message;
  EXPECT_NE(logged.find("starting with virtual:noise 160x120"), std::string::npos) << logged;
  auto& supervisor = dynamic_cast<capture::Supervisor&>(**source);
  EXPECT_EQ(supervisor.state(), capture::Supervisor::State::Closed);
  Frame frame;
  double timestamp = 0;
  for (int k = 0; k < 100; ++k) {
    ASSERT_TRUE((*source)->next(frame, timestamp));
    clock.wait_until(timestamp);
  }
  EXPECT_GE(supervisor.stats().presence_checks, 2u);
  EXPECT_EQ(supervisor.state(), capture::Supervisor::State::Closed);
}

TEST(Libcamera, ACameraStreams) {
  SKIP_WITHOUT_LIBCAMERA();
  auto cameras = capture::list_libcamera_cameras();
  ASSERT_TRUE(cameras);
  if (cameras->empty()) {
    GTEST_SKIP() << "libcamera sees no camera on this machine: streaming is tested where one is plugged in "
                    "(capture/README.md: a UVC webcam, or vimc where the kernel has it)";
  }
  auto source = open_source("libcamera:0?size=640x480");
  ASSERT_TRUE(source) << source.error().message;
  Frame frame;
  double timestamp = -1;
  for (int k = 0; k < 10; ++k) ASSERT_TRUE((*source)->next(frame, timestamp));
  EXPECT_EQ(frame.format, (*source)->info().format);
  EXPECT_GT(timestamp, 0);
}

TEST(Libcamera, TheDevicesCommandListsThem) {
  const auto result = test::run_stfx("devices");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  std::string why_not;
  if (!capture::libcamera_available(why_not)) {
    EXPECT_NE(result.output.find("libcamera: not available"), std::string::npos) << result.output;
    return;
  }
  auto cameras = capture::list_libcamera_cameras();
  ASSERT_TRUE(cameras);
  if (cameras->empty()) {
    EXPECT_NE(result.output.find("libcamera: no cameras\n"), std::string::npos) << result.output;
  } else {
    EXPECT_NE(result.output.find("libcamera:" + cameras->front().id), std::string::npos) << result.output;
  }
  // libcamera's own warnings (no IPA modules here) stay out of the listing.
  EXPECT_EQ(result.output.find("IPAManager"), std::string::npos) << result.output;
}

}  // namespace
}  // namespace stfx
