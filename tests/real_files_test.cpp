// Files made by other tools, as users bring them (issue 15 A): stream-copied
// cuts with edit lists, rotation metadata, grey and deep video, variable frame
// rate, full-range and 4:2:2/4:4:4 y4m, and `--renderer auto` with YUV input.
// ffmpeg makes each file and is the reference for what it holds.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>

#include "test_support.h"

namespace stfx {
namespace {

namespace fs = std::filesystem;
using test::run_command;
using test::run_stfx;
using test::ScratchDir;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kClip = test::source_path("tests/data/media/car-detection.mp4");

std::string ffmpeg() {
  return std::string(STFX_FFMPEG) + " -hide_banner -loglevel error -y ";
}

std::string ffprobe() {
  return fs::path(STFX_FFMPEG).parent_path() / "ffprobe";
}

#define REQUIRE_FFMPEG()                                                                                      \
  do {                                                                                                        \
    if (std::string(STFX_FFMPEG).empty()) GTEST_SKIP() << "ffmpeg is not installed (apt-get install ffmpeg)"; \
  } while (false)

void make(const std::string& arguments) {
  const auto made = run_command(ffmpeg() + arguments);
  ASSERT_EQ(made.exit_code, 0) << arguments << "\n" << made.output;
}

// The value after "KEY:" in `stfx info`'s output.
std::string info_field(const std::string& info, const std::string& key) {
  const std::regex line("(^|\n)" + key + ":\\s*([^\n]*)");
  std::smatch match;
  if (!std::regex_search(info, match, line)) return "(no " + key + " line)";
  return match[2];
}

// Frames ffprobe decodes (what players show).
int frames_decoded(const std::string& path) {
  const auto probed = run_command(ffprobe() +
                                  " -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames "
                                  "-of csv=p=0 " +
                                  path);
  return std::atoi(probed.output.c_str());
}

// Packed RGB24 of an image or one frame of a video, decoded by ffmpeg.
std::string rgb_of(const std::string& path, const std::string& filters = "") {
  ScratchDir dir;
  const std::string raw = dir.file("out.rgb");
  const auto made = run_command(ffmpeg() + "-i " + path + (filters.empty() ? "" : " -vf '" + filters + "'") +
                                " -frames:v 1 -f rawvideo -pix_fmt rgb24 " + raw);
  if (made.exit_code != 0) return "";
  return test::read_file(raw);
}

double mean_abs_difference(const std::string& a, const std::string& b) {
  if (a.size() != b.size() || a.empty()) return 1e9;
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sum += std::abs(static_cast<int>(static_cast<unsigned char>(a[i])) - static_cast<unsigned char>(b[i]));
  }
  return sum / static_cast<double>(a.size());
}

// The identity plane: output frame k is input frame k, pixel for pixel.
constexpr const char* kIdentity = "--front '-0.5,-0.5,0;1,0,0;0,1,0' --interp nearest";

// A stream-copied cut starts at the keyframe before the cut, and an edit list
// hides the frames before it: the container's sample count is larger than
// what decodes. stfx counts, indexes and refuses ranges by what decodes.
TEST(RealFiles, EditListCutCountsWhatDecodes) {
  REQUIRE_FFMPEG();
  ScratchDir dir;
  const std::string cut = dir.file("cut.mp4");
  make("-ss 1.3 -i " + kClip + " -t 2 -an -c copy " + cut);
  const int decoded = frames_decoded(cut);
  ASSERT_GT(decoded, 10);
  const auto info = run_stfx("info " + cut);
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_EQ(info_field(info.output, "frames"), std::to_string(decoded)) << info.output;

  // Past the end: exit 2 naming the real count, nothing written.
  const auto past = run_stfx("render " + cut + " " + kIdentity + " --frames 0:" + std::to_string(decoded + 5) + " -o " +
                             dir.file("past.mp4"));
  EXPECT_EQ(past.exit_code, 2) << past.output;
  EXPECT_THAT(past.output, HasSubstr("it has " + std::to_string(decoded) + " frames"));
  EXPECT_FALSE(fs::exists(dir.file("past.mp4")));

  // The last frame stfx reads is the last frame ffmpeg shows.
  const std::string last = std::to_string(decoded - 1);
  const auto rendered = run_stfx("render " + cut + " " + kIdentity + " --frames " + last + ":" +
                                 std::to_string(decoded) + " -o " + dir.file("last.png"));
  ASSERT_EQ(rendered.exit_code, 0) << rendered.output;
  const std::string ours = rgb_of(dir.file("last.png"));
  const std::string theirs = rgb_of(cut, "select=eq(n\\," + last + ")");
  EXPECT_LT(mean_abs_difference(ours, theirs), 1.0);
}

// The bytes of a packed RGB24 image of width x height rotated/flipped by
// `degrees` clockwise, as players show it.
std::string rotated_rgb(const std::string& stored, int width, int height, int degrees) {
  const bool swaps = degrees == 90 || degrees == 270;
  const int out_width = swaps ? height : width;
  const int out_height = swaps ? width : height;
  std::string out(stored.size(), '\0');
  for (int y = 0; y < out_height; ++y) {
    for (int x = 0; x < out_width; ++x) {
      int sx = x;
      int sy = y;
      if (degrees == 90) {
        sx = y;
        sy = height - 1 - x;
      } else if (degrees == 180) {
        sx = width - 1 - x;
        sy = height - 1 - y;
      } else if (degrees == 270) {
        sx = width - 1 - y;
        sy = x;
      }
      for (int c = 0; c < 3; ++c) {
        out[static_cast<std::size_t>((y * out_width + x) * 3 + c)] =
            stored[static_cast<std::size_t>((sy * width + sx) * 3 + c)];
      }
    }
  }
  return out;
}

// Rotation metadata: frames are shown as players show them (ffmpeg's
// autorotate), `--no-autorotate` keeps the stored ones, `info` says which.
TEST(RealFiles, RotationIsAppliedAsPlayersDo) {
  REQUIRE_FFMPEG();
  ScratchDir dir;
  const auto plain = run_stfx("info " + kClip);
  EXPECT_THAT(plain.output, Not(HasSubstr("orientation:")));
  const std::string stored_png = dir.file("stored.png");
  ASSERT_EQ(run_stfx("render " + kClip + " " + kIdentity + " --frames 0:1 -o " + stored_png).exit_code, 0);
  const std::string stored = rgb_of(stored_png);
  ASSERT_EQ(stored.size(), 768U * 432U * 3U);
  for (const int degrees : {90, 180, 270}) {
    const std::string name = std::to_string(degrees);
    const std::string rotated = dir.file("r" + name + ".mp4");
    make("-i " + kClip + " -t 1 -an -c copy -metadata:s:v rotate=" + name + " " + rotated);
    const auto info = run_stfx("info " + rotated);
    ASSERT_EQ(info.exit_code, 0) << info.output;
    EXPECT_EQ(info_field(info.output, "size"), degrees == 180 ? "768x432" : "432x768") << degrees;
    // ffmpeg 5.1 writes rotate=N as a display matrix of N degrees
    // counter-clockwise; what players do with it is checked below against
    // ffmpeg itself, this only reads which turn stfx says it applies.
    const std::string orientation = info_field(info.output, "orientation");
    EXPECT_THAT(orientation, HasSubstr("(applied"));
    const int clockwise = orientation.find("180") != std::string::npos                 ? 180
                          : orientation.find("counter-clockwise") != std::string::npos ? 270
                          : orientation.find("clockwise") != std::string::npos         ? 90
                                                                                       : -1;
    EXPECT_EQ(clockwise, 360 - degrees) << orientation;

    // Exactly the stored frame turned, and as ffmpeg shows it.
    const std::string png = dir.file("r" + name + ".png");
    const auto shown = run_stfx("render " + rotated + " " + kIdentity + " --frames 0:1 -o " + png);
    ASSERT_EQ(shown.exit_code, 0) << shown.output;
    const std::string ours = rgb_of(png);
    EXPECT_TRUE(ours == rotated_rgb(stored, 768, 432, clockwise)) << degrees << " degrees: not the stored frame turned";
    EXPECT_LT(mean_abs_difference(ours, rgb_of(rotated)), 2.0) << degrees << " degrees: not as ffmpeg shows it";

    const std::string kept = dir.file("k" + name + ".png");
    const auto as_stored = run_stfx("render " + rotated + " " + kIdentity + " --frames 0:1 --no-autorotate -o " + kept);
    ASSERT_EQ(as_stored.exit_code, 0) << as_stored.output;
    EXPECT_TRUE(rgb_of(kept) == stored) << degrees << " degrees, --no-autorotate";
    const auto info_kept = run_stfx("info --no-autorotate " + rotated);
    EXPECT_EQ(info_field(info_kept.output, "size"), "768x432");
    EXPECT_THAT(info_field(info_kept.output, "orientation"), HasSubstr("not applied"));
  }
}

// A grey video stays one channel (a third of the memory of RGB).
TEST(RealFiles, GreyVideoStaysOneChannel) {
  REQUIRE_FFMPEG();
  ScratchDir dir;
  const std::string grey = dir.file("grey.mkv");
  make("-f lavfi -i testsrc=size=64x48:rate=25 -frames:v 10 -pix_fmt gray -c:v ffv1 " + grey);
  const auto info = run_stfx("info " + grey);
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_EQ(info_field(info.output, "colour"), "grey (1 channel, 8 bit)");
  // A third of the memory of the same clip in colour.
  const std::string colour = dir.file("colour.mkv");
  make("-f lavfi -i testsrc=size=64x48:rate=25 -frames:v 10 -pix_fmt rgb24 -c:v ffv1 " + colour);
  const auto colour_info = run_stfx("info " + colour);
  EXPECT_EQ(info_field(colour_info.output, "colour"), "RGB (3 channels, 8 bit)");
  const auto bytes = [](const std::string& text) {
    const std::regex number("\\(([0-9]+) bytes\\)");
    std::smatch match;
    return std::regex_search(text, match, number) ? std::atof(match[1].str().c_str()) : 0.0;
  };
  const double grey_bytes = bytes(info_field(info.output, "memory"));
  ASSERT_GT(grey_bytes, 0);
  EXPECT_NEAR(bytes(info_field(colour_info.output, "memory")) / grey_bytes, 3.0, 0.1);
  // The pixels are the file's grey levels.
  const auto rendered = run_stfx("render " + grey + " " + kIdentity + " --frames 3:4 -o " + dir.file("g.raw"));
  ASSERT_EQ(rendered.exit_code, 0) << rendered.output;
  ASSERT_EQ(run_command(ffmpeg() + "-i " + grey + " -vf 'select=eq(n\\,3)' -frames:v 1 -f rawvideo -pix_fmt gray " +
                        dir.file("ref.gray"))
                .exit_code,
            0);
  EXPECT_EQ(test::read_file(dir.file("g.raw")), test::read_file(dir.file("ref.gray")));
}

// Deeper sources are processed at 8 bits, and stfx says so: info always,
// render once.
TEST(RealFiles, DeepSourcesSayTheyAreReducedToEightBits) {
  REQUIRE_FFMPEG();
  ScratchDir dir;
  const std::string video = dir.file("ten.mkv");
  make("-f lavfi -i testsrc=size=64x48:rate=25 -frames:v 4 -pix_fmt yuv420p10le -c:v ffv1 " + video);
  const std::string png = dir.file("deep.png");
  make("-f lavfi -i testsrc=size=64x48 -frames:v 1 -pix_fmt rgb48be " + png);
  for (const auto& [path, bits] : {std::pair{video, 10}, std::pair{png, 16}}) {
    const auto info = run_stfx("info " + path);
    ASSERT_EQ(info.exit_code, 0) << info.output;
    EXPECT_THAT(info_field(info.output, "colour"),
                HasSubstr(std::to_string(bits) + "-bit source, processed at 8 bits"));
    const auto rendered =
        run_stfx("render " + path + " " + kIdentity + " --frames 0:1 -o " + dir.file("o.png") + " --force");
    ASSERT_EQ(rendered.exit_code, 0) << rendered.output;
    const std::string warning = std::to_string(bits) + "-bit source, processed at 8 bits";
    const auto first = rendered.output.find(warning);
    EXPECT_NE(first, std::string::npos) << rendered.output;
    EXPECT_EQ(rendered.output.find(warning, first + 1), std::string::npos) << "warned more than once";
  }
  const auto eight = run_stfx("info " + kClip);
  EXPECT_THAT(eight.output, Not(HasSubstr("processed at 8 bits")));
}

// Variable frame rate: one rule for every container, the mean rate of the
// timestamps ((n - 1) / span), so the same clip gives the same rate from mkv
// and mp4.
TEST(RealFiles, VariableFrameRateIsTheMeanOfTheTimestamps) {
  REQUIRE_FFMPEG();
  ScratchDir dir;
  // 30 frames at 30 fps, then 20 at 10 fps: the frames start at 0, 1/30, ...,
  // 29/30, then 1.0, 1.1, ..., 2.9 s: 49 intervals over 2.9 s.
  const std::string timing = "setpts='if(lt(N\\,30)\\,N/30\\,1+(N-30)/10)/TB'";
  double rates[2] = {0, 0};
  int index = 0;
  for (const std::string ext : {"mkv", "mp4"}) {
    const std::string clip = dir.file("vfr." + ext);
    make("-f lavfi -i testsrc=size=64x48:rate=30 -frames:v 50 -vf " + timing + " -fps_mode vfr " +
         (ext == "mp4" ? "-c:v mpeg4 -q:v 2 " : "-c:v ffv1 ") + clip);
    const auto info = run_stfx("info " + clip);
    ASSERT_EQ(info.exit_code, 0) << info.output;
    EXPECT_EQ(info_field(info.output, "frames"), "50") << ext;
    rates[index++] = std::atof(info_field(info.output, "fps").c_str());
  }
  const double expected = 49.0 / 2.9;
  EXPECT_NEAR(rates[0], expected, 0.05) << "mkv";
  EXPECT_NEAR(rates[1], expected, 0.05) << "mp4";
}

// y4m from ffmpeg as users make it: full range (yuvj sources, XCOLORRANGE=FULL)
// and 4:2:2 / 4:4:4 read with ffmpeg's colours; 10-bit refused as 8-bit only.
TEST(RealFiles, Y4mFromFfmpegHasFfmpegsColours) {
  REQUIRE_FFMPEG();
  ScratchDir dir;
  const std::string source = "-f lavfi -i testsrc2=size=128x96:rate=25 -frames:v 3 ";
  for (const std::string format : {"yuvj420p", "yuv422p", "yuv444p", "yuv420p"}) {
    const std::string y4m = dir.file(format + ".y4m");
    make(source + "-pix_fmt " + format + " -strict -1 " + y4m);
    if (format == "yuvj420p") {
      ASSERT_THAT(test::read_file(y4m).substr(0, 100), HasSubstr("XCOLORRANGE=FULL"));
    }
    const std::string png = dir.file(format + ".png");
    const auto rendered = run_stfx("render " + y4m + " " + kIdentity + " --frames 1:2 -o " + png);
    ASSERT_EQ(rendered.exit_code, 0) << rendered.output;
    // 4:2:2 and 4:4:4 are read as 4:2:0: ffmpeg's reference is subsampled too.
    const bool subsampled = format == "yuv422p" || format == "yuv444p";
    const double error = mean_abs_difference(
        rgb_of(png), rgb_of(y4m, std::string("select=eq(n\\,1)") + (subsampled ? ",format=yuv420p" : "")));
    // Limited-range 4:2:0 through both converters differs by rounding and
    // chroma interpolation; before full range was honoured the error was ~9.
    EXPECT_LT(error, 3.0) << format;
  }
  const std::string deep = dir.file("deep.y4m");
  make(source + "-pix_fmt yuv420p10le -strict -1 " + deep);
  const auto refused = run_stfx("info " + deep);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_THAT(refused.output, HasSubstr("8-bit only"));
}

// ffprobe's word for the first video stream: "codec_name,nb_read_frames".
std::string probe_codec_and_frames(const std::string& path) {
  auto probed =
      run_command(ffprobe() +
                  " -v error -count_frames -select_streams v:0 -show_entries stream=codec_name,nb_read_frames "
                  "-of csv=p=0 " +
                  path);
  while (!probed.output.empty() && probed.output.back() == '\n') probed.output.pop_back();
  return probed.output;
}

// Video outputs: the encoder the container calls for (VP9 in WebM), any
// codec by --codec, quality by --crf, and an animated GIF for .gif.
TEST(RealFiles, VideoOutputsTakeTheContainersCodecOrTheOneAsked) {
  REQUIRE_FFMPEG();
  ScratchDir dir;
  const std::string sweep =
      " --front '-0.5,-0.5,0;1,0,0;0,1,0' --back '-0.5,-0.5,5;1,0,0;0,1,0' --slices 6 --size 128x72 "
      "--scale 6 --frames 0:10 -o ";
  const auto render = [&](const std::string& out, const std::string& extra) {
    const auto result = run_stfx("render " + kClip + sweep + dir.file(out) + " " + extra);
    EXPECT_EQ(result.exit_code, 0) << out << " " << extra << "\n" << result.output;
    return probe_codec_and_frames(dir.file(out));
  };
  EXPECT_EQ(render("a.webm", ""), "vp9,6");
  EXPECT_EQ(render("b.webm", "--codec av1"), "av1,6");
  EXPECT_EQ(render("c.mp4", "--codec hevc"), "hevc,6");
  EXPECT_EQ(render("d.mov", "--codec prores"), "prores,6");
  EXPECT_EQ(render("e.mkv", "--codec ffv1"), "ffv1,6");
  EXPECT_EQ(render("f.mp4", ""), "h264,6");
  EXPECT_EQ(render("g.gif", ""), "gif,6");
  // Lower CRF, more bytes.
  render("fine.mp4", "--crf 10");
  render("coarse.mp4", "--crf 40");
  EXPECT_GT(fs::file_size(dir.file("fine.mp4")), fs::file_size(dir.file("coarse.mp4")));
  // Refusals name the reason, before anything is written.
  const auto wrong = run_stfx("render " + kClip + sweep + dir.file("h.webm") + " --codec h264");
  EXPECT_EQ(wrong.exit_code, 2) << wrong.output;
  EXPECT_THAT(wrong.output, HasSubstr("webm holds vp9 or av1"));
  const auto range = run_stfx("render " + kClip + sweep + dir.file("i.mp4") + " --crf 60");
  EXPECT_EQ(range.exit_code, 2) << range.output;
  EXPECT_THAT(range.output, HasSubstr("0..51"));
  EXPECT_FALSE(fs::exists(dir.file("h.webm")));
  EXPECT_FALSE(fs::exists(dir.file("i.mp4")));
}

// A YUV input (three volumes: Y, U, V) renders on every renderer the table
// offers: each component on its own renderer of the chosen kind. Nearest on
// the identity plane gives the input's first frame byte for byte, and an
// oblique plane the software renderer's bytes.
TEST(RealFiles, YuvInputRendersOnEveryRenderer) {
  REQUIRE_FFMPEG();
  ScratchDir dir;
  const std::string y4m = dir.file("in.y4m");
  make("-f lavfi -i testsrc=size=64x48:rate=25 -frames:v 4 -pix_fmt yuv420p " + y4m);
  const auto first = [](const std::string& text) { return text.substr(text.find("FRAME"), 6 + 64 * 48 * 3 / 2); };
  const std::string oblique = " --front '-3.5,-2.5,0.2;0.93,0.05,0.04;-0.04,0.97,0.03' --interp nearest -o ";
  const auto software = run_stfx("render " + y4m + oblique + dir.file("software.y4m"));
  ASSERT_EQ(software.exit_code, 0) << software.output;
  int ran = 0;
  for (const std::string renderer : {"software", "auto", "gles", "volumepro"}) {
    const std::string out = dir.file(renderer + ".identity.y4m");
    const auto identity = run_stfx("render " + y4m + " " + kIdentity + " --renderer " + renderer + " -o " + out);
    if (identity.exit_code != 0 && renderer == "gles") {
      EXPECT_THAT(identity.output, HasSubstr("gles")) << identity.output;  // not here: says why
      continue;
    }
    ASSERT_EQ(identity.exit_code, 0) << renderer << ": " << identity.output;
    EXPECT_TRUE(first(test::read_file(out)) == first(test::read_file(y4m))) << renderer << ": not the input's frame";
    const std::string tilted = dir.file(renderer + ".oblique.y4m");
    const auto sampled = run_stfx("render " + y4m + oblique + tilted + " --renderer " + renderer);
    ASSERT_EQ(sampled.exit_code, 0) << renderer << ": " << sampled.output;
    EXPECT_TRUE(test::read_file(tilted) == test::read_file(dir.file("software.y4m"))) << renderer;
    ++ran;
  }
  EXPECT_GE(ran, 3);
}

}  // namespace
}  // namespace stfx
