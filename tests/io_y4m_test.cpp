// YUV4MPEG2 reader and writer: round trips, header variants, malformed files,
// and agreement with FFmpeg where it is installed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "frame_helpers.h"
#include "io/format.h"
#include "io/readers_writers.h"
#include "test_support.h"

namespace stfx {
namespace {

using test::ScratchDir;
using ::testing::HasSubstr;

// The planes of every frame back to back, as ffmpeg's rawvideo writes them.
std::string raw_bytes(const std::vector<Frame>& frames) {
  std::string out;
  for (const Frame& frame : frames) {
    for (int p = 0; p < frame.format.plane_count(); ++p) {
      const auto& pixels = frame.planes[static_cast<std::size_t>(p)].pixels;
      out.append(reinterpret_cast<const char*>(pixels.data()), pixels.size());
    }
  }
  return out;
}

void write_all(const std::string& path, const std::vector<Frame>& frames, double fps = 25.0) {
  OutputOptions options;
  options.fps = fps;
  auto writer = io::open_y4m_writer(path, frames.at(0).format, options);
  ASSERT_TRUE(writer) << writer.error().message;
  test::write_frames(**writer, frames);
}

// Expects opening `path` to fail as bad input with a message naming it.
std::string open_error(const std::string& path) {
  auto reader = io::open_y4m_reader(path);
  EXPECT_FALSE(reader) << path << " opened";
  if (reader) return {};
  EXPECT_EQ(reader.error().kind, ErrorKind::BadInput) << reader.error().message;
  EXPECT_THAT(reader.error().message, HasSubstr(path));
  EXPECT_EQ(reader.error().message.find('\n'), std::string::npos);
  return reader.error().message;
}

std::string header_of(const std::string& path) {
  const std::string text = test::read_file(path);
  return text.substr(0, text.find('\n') + 1);
}

TEST(Y4m, RoundTripYuv420OddSize) {
  ScratchDir dir;
  const std::string path = dir.file("odd.y4m");
  const auto frames = test::pattern_frames({33, 17, ColourModel::Yuv420}, 4);
  write_all(path, frames);
  EXPECT_EQ(header_of(path), "YUV4MPEG2 W33 H17 F25:1 Ip A1:1 C420jpeg\n");
  EXPECT_EQ(test::read_file(path).size(), header_of(path).size() + 4 * (6 + 33 * 17 + 2 * 17 * 9));
  auto reader = io::open_y4m_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  const StreamInfo& info = (*reader)->info();
  EXPECT_EQ(info.format, (FrameFormat{33, 17, ColourModel::Yuv420}));
  EXPECT_EQ(info.frame_count, 4U);
  EXPECT_DOUBLE_EQ(info.fps, 25.0);
  EXPECT_EQ(info.description, "YUV4MPEG2 4:2:0");
  test::expect_same_frames(test::read_all(**reader), frames);
}

TEST(Y4m, RoundTripMono) {
  ScratchDir dir;
  const std::string path = dir.file("grey.y4m");
  const auto frames = test::pattern_frames({20, 11, ColourModel::Grey}, 3);
  write_all(path, frames, 12.5);
  EXPECT_EQ(header_of(path), "YUV4MPEG2 W20 H11 F25:2 Ip A1:1 Cmono\n");
  auto reader = io::open_y4m_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().format.model, ColourModel::Grey);
  EXPECT_DOUBLE_EQ((*reader)->info().fps, 12.5);
  test::expect_same_frames(test::read_all(**reader), frames);
}

TEST(Y4m, WriterFrameRatesAreRationals) {
  const std::vector<std::pair<double, std::string>> cases{{25.0, "F25:1"}, {29.97, "F30000:1001"},
                                                          {12.5, "F25:2"}, {23.976, "F24000:1001"},
                                                          {60.0, "F60:1"}, {7.25, "F29:4"}};
  for (const auto& [fps, tag] : cases) {
    ScratchDir dir;
    const std::string path = dir.file("rate.y4m");
    write_all(path, test::pattern_frames({8, 8, ColourModel::Yuv420}, 1), fps);
    EXPECT_THAT(header_of(path), HasSubstr(" " + tag + " ")) << fps;
    auto reader = io::open_y4m_reader(path);
    ASSERT_TRUE(reader) << reader.error().message;
    EXPECT_NEAR((*reader)->info().fps, fps, 1e-3);
  }
  ScratchDir dir;
  OutputOptions options;
  options.fps = 0;
  auto writer = io::open_y4m_writer(dir.file("zero.y4m"), {8, 8, ColourModel::Yuv420}, options);
  ASSERT_FALSE(writer);
  EXPECT_EQ(writer.error().kind, ErrorKind::BadInput);
}

TEST(Y4m, AcceptsEvery420TagAndMissingTag) {
  const FrameFormat format{6, 4, ColourModel::Yuv420};
  const std::string pixels = raw_bytes(test::pattern_frames(format, 1));
  for (const std::string tag : {" C420", " C420jpeg", " C420paldv", " C420mpeg2", ""}) {
    ScratchDir dir;
    const std::string path = dir.file("tag.y4m");
    test::write_file(path, "YUV4MPEG2 W6 H4 F30:1 It A0:0" + tag + " XYSCSS=420\nFRAME\n" + pixels);
    auto reader = io::open_y4m_reader(path);
    ASSERT_TRUE(reader) << tag << ": " << reader.error().message;
    EXPECT_EQ((*reader)->info().format, format) << tag;
    EXPECT_DOUBLE_EQ((*reader)->info().fps, 30.0);
    EXPECT_EQ(raw_bytes(test::read_all(**reader)), pixels) << tag;
  }
}

TEST(Y4m, MissingFrameRateMeans25) {
  ScratchDir dir;
  const std::string path = dir.file("norate.y4m");
  test::write_file(path, "YUV4MPEG2 W2 H2 Cmono\nFRAME\nabcd");
  auto reader = io::open_y4m_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_DOUBLE_EQ((*reader)->info().fps, 25.0);
  EXPECT_EQ((*reader)->info().format.model, ColourModel::Grey);
}

TEST(Y4m, FrameHeadersWithParametersAreCountedExactly) {
  ScratchDir dir;
  const std::string path = dir.file("params.y4m");
  test::write_file(path, "YUV4MPEG2 W2 H2 Cmono\nFRAME Ip\nabcdFRAME\nefghFRAME XFOO=1 Ib\nijkl");
  auto reader = io::open_y4m_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().frame_count, 3U);
  EXPECT_EQ(raw_bytes(test::read_all(**reader)), "abcdefghijkl");
}

TEST(Y4m, SkipAndReuseOfPlanes) {
  ScratchDir dir;
  const std::string path = dir.file("skip.y4m");
  const auto frames = test::pattern_frames({10, 6, ColourModel::Yuv420}, 5);
  write_all(path, frames);
  auto reader = io::open_y4m_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  Frame frame;
  frame.allocate((*reader)->info().format);
  const std::uint8_t* y = frame.planes[0].pixels.data();
  ASSERT_TRUE((*reader)->read(frame));
  ASSERT_TRUE((*reader)->skip(2));
  auto got = (*reader)->read(frame);
  ASSERT_TRUE(got && *got);
  EXPECT_EQ(frame.planes[0].pixels, frames[3].planes[0].pixels);
  EXPECT_EQ(frame.planes[0].pixels.data(), y) << "the reader reallocated the caller's plane";
  ASSERT_TRUE((*reader)->skip(10));
  got = (*reader)->read(frame);
  ASSERT_TRUE(got);
  EXPECT_FALSE(*got);
}

TEST(Y4m, RejectsUnsupportedColourSpacesByName) {
  for (const std::string tag : {"C411", "Cfoo"}) {
    ScratchDir dir;
    const std::string path = dir.file("c.y4m");
    test::write_file(path, "YUV4MPEG2 W4 H4 F25:1 " + tag + "\nFRAME\n" + std::string(48, 'x'));
    const std::string message = open_error(path);
    EXPECT_THAT(message, HasSubstr(tag + " is not supported; stfx reads 8-bit 4:2:0, 4:2:2, 4:4:4 and mono"));
  }
}

// F0:0 ("unknown" in the format) reads as 25 fps, and says so.
TEST(Y4m, AnUnknownRateSaysItIsAssumed) {
  ScratchDir dir;
  const std::string path = dir.file("r.y4m");
  test::write_file(path, "YUV4MPEG2 W2 H2 F0:0 Cmono\nFRAME\nabcd");
  auto reader = open_reader(path, {});
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().fps, 25.0);
  EXPECT_THAT((*reader)->info().description, HasSubstr("frame rate unknown (F0:0: 25 assumed)"));
}

TEST(Y4m, RefusesDeepSamplesAsEightBitOnly) {
  for (const std::string tag : {"C420p10", "C422p12", "C444p16", "Cmono16", "Cmono12"}) {
    ScratchDir dir;
    const std::string path = dir.file("c.y4m");
    test::write_file(path, "YUV4MPEG2 W4 H4 F25:1 " + tag + "\nFRAME\n" + std::string(96, 'x'));
    EXPECT_THAT(open_error(path), HasSubstr(tag + " has more than 8 bits per sample; stfx reads 8-bit only")) << tag;
  }
}

// 4:2:2 and 4:4:4 are read as 4:2:0: luma as stored, each 4:2:0 chroma sample
// the rounded mean of the stored samples it covers (edges clamped).
TEST(Y4m, ReadsFourTwoTwoAndFourFourFourAsFourTwoZero) {
  const int w = 5;
  const int h = 3;
  for (const bool c444 : {false, true}) {
    ScratchDir dir;
    const std::string path = dir.file("c.y4m");
    const int cw = c444 ? w : (w + 1) / 2;
    std::string planes;
    for (int i = 0; i < w * h; ++i) planes += static_cast<char>(10 + i);
    std::vector<int> u(static_cast<std::size_t>(cw * h));
    std::vector<int> v(u.size());
    for (std::size_t i = 0; i < u.size(); ++i) {
      u[i] = static_cast<int>(40 + 7 * i);
      v[i] = static_cast<int>(200 - 5 * i);
    }
    for (const int value : u) planes += static_cast<char>(value);
    for (const int value : v) planes += static_cast<char>(value);
    test::write_file(path, std::string("YUV4MPEG2 W5 H3 F25:1 ") + (c444 ? "C444" : "C422") + "\nFRAME\n" + planes);
    auto reader = open_reader(path, {});
    ASSERT_TRUE(reader) << reader.error().message;
    EXPECT_EQ((*reader)->info().format, (FrameFormat{w, h, ColourModel::Yuv420}));
    EXPECT_THAT((*reader)->info().description, HasSubstr(c444 ? "4:4:4 (chroma averaged to 4:2:0)" : "4:2:2"));
    Frame frame;
    frame.allocate((*reader)->info().format);
    auto got = (*reader)->read(frame);
    ASSERT_TRUE(got && *got);
    for (int i = 0; i < w * h; ++i) EXPECT_EQ(frame.planes[0].pixels[static_cast<std::size_t>(i)], 10 + i);
    const auto expect = [&](const std::vector<int>& stored, const Image& plane) {
      for (int y = 0; y < plane.layout.height; ++y) {
        for (int x = 0; x < plane.layout.width; ++x) {
          const int x0 = c444 ? 2 * x : x;
          const int x1 = std::min(c444 ? 2 * x + 1 : x, cw - 1);
          const int y0 = 2 * y;
          const int y1 = std::min(2 * y + 1, h - 1);
          const auto at = [&](int xx, int yy) { return stored[static_cast<std::size_t>(yy * cw + xx)]; };
          const int mean = (at(x0, y0) + at(x1, y0) + at(x0, y1) + at(x1, y1) + 2) / 4;
          EXPECT_EQ(plane.row(y)[x], mean) << "at " << x << "," << y << (c444 ? " (4:4:4)" : " (4:2:2)");
        }
      }
    };
    expect(u, frame.planes[1]);
    expect(v, frame.planes[2]);
  }
}

// XCOLORRANGE=FULL (ffmpeg's tag for yuvj sources): samples are mapped to
// stfx's limited range, Y 0 -> 16, 255 -> 235, chroma 0 -> 16, 128 -> 128,
// 255 -> 240; LIMITED and no tag read as stored.
TEST(Y4m, HonoursFullRange) {
  for (const std::string tag : {" XCOLORRANGE=FULL", " XCOLORRANGE=LIMITED", ""}) {
    ScratchDir dir;
    const std::string path = dir.file("r.y4m");
    const std::string planes = std::string("\x00\x80\xff\x40", 4) + std::string("\x00", 1) + std::string("\xff", 1);
    test::write_file(path, "YUV4MPEG2 W2 H2 F25:1 C420jpeg" + tag + "\nFRAME\n" + planes);
    auto reader = open_reader(path, {});
    ASSERT_TRUE(reader) << reader.error().message;
    Frame frame;
    frame.allocate((*reader)->info().format);
    auto got = (*reader)->read(frame);
    ASSERT_TRUE(got && *got);
    const bool full = tag == " XCOLORRANGE=FULL";
    const std::vector<std::uint8_t> y =
        full ? std::vector<std::uint8_t>{16, 126, 235, 71} : std::vector<std::uint8_t>{0, 128, 255, 64};
    EXPECT_EQ(frame.planes[0].pixels, y) << tag;
    EXPECT_EQ(frame.planes[1].pixels[0], full ? 16 : 0) << tag;
    EXPECT_EQ(frame.planes[2].pixels[0], full ? 240 : 255) << tag;
  }
  ScratchDir dir;
  const std::string path = dir.file("bad.y4m");
  test::write_file(path, "YUV4MPEG2 W2 H2 F25:1 XCOLORRANGE=HALF\nFRAME\n" + std::string(6, 'x'));
  EXPECT_THAT(open_error(path), HasSubstr("XCOLORRANGE=HALF"));
}

TEST(Y4m, RejectsTruncatedLastFrame) {
  ScratchDir dir;
  const std::string path = dir.file("cut.y4m");
  write_all(path, test::pattern_frames({8, 8, ColourModel::Yuv420}, 3));
  std::string text = test::read_file(path);
  text.resize(text.size() - 10);
  test::write_file(path, text);
  EXPECT_THAT(open_error(path), HasSubstr(path + ": frame 2: truncated: 86 of 96 bytes"));
  // Cut inside the FRAME line itself.
  text.resize(text.size() - 86 - 3);
  test::write_file(path, text);
  EXPECT_THAT(open_error(path), HasSubstr(path + ": frame 2: "));
}

TEST(Y4m, RejectsBytesWhereAFrameHeaderBelongs) {
  ScratchDir dir;
  const std::string path = dir.file("junk.y4m");
  test::write_file(path, "YUV4MPEG2 W2 H2 Cmono\nFRAME\nabcdFRAMX\nefgh");
  EXPECT_THAT(open_error(path), HasSubstr(path + ": frame 1: expected a FRAME header"));
  test::write_file(path, "YUV4MPEG2 W2 H2 Cmono\nFRAME\nabcdeFRAME\nefgh");
  EXPECT_THAT(open_error(path), HasSubstr(path + ": frame 1: "));
  test::write_file(path, "YUV4MPEG2 W2 H2 Cmono\nFRAMES\nabcd");
  EXPECT_THAT(open_error(path), HasSubstr(path + ": frame 0: "));
}

TEST(Y4m, RejectsBadHeaders) {
  ScratchDir dir;
  const std::string path = dir.file("bad.y4m");
  const std::vector<std::pair<std::string, std::string>> cases{
      {"", "empty file"},
      {"RIFF1234WAVE\n", "not a YUV4MPEG2 file"},
      {"YUV4MPEG3 W2 H2\n", "not a YUV4MPEG2 file"},
      {"YUV4MPEG2W2 H2\n", "not a YUV4MPEG2 file"},
      {"YUV4MPEG2 W2 H2", "not terminated"},
      {"YUV4MPEG2 H2 Cmono\nFRAME\nab", "no width"},
      {"YUV4MPEG2 W2 Cmono\nFRAME\nab", "no height"},
      {"YUV4MPEG2 W999999999 H2\nFRAME\n", "width 999999999 is outside 1..32768"},
      {"YUV4MPEG2 W2 H99999999999999999999999999\n", "bad height"},
      {"YUV4MPEG2 W0 H2\n", "width 0 is outside"},
      {"YUV4MPEG2 W-4 H2\n", "bad width"},
      {"YUV4MPEG2 Wx H2\n", "bad width"},
      {"YUV4MPEG2 W2 H2 F25\n", "bad frame rate"},
      {"YUV4MPEG2 W2 H2 F25:0\n", "not positive"},
      {"YUV4MPEG2 W2 H2 Cmono\n", "no frames"},
      {"YUV4MPEG2 W2 H2 C\x01\x02\n", "C?? is not supported"},
  };
  for (const auto& [contents, problem] : cases) {
    test::write_file(path, contents);
    EXPECT_THAT(open_error(path), HasSubstr(problem)) << contents;
  }
  EXPECT_THAT(open_error(dir.file("none.y4m")), HasSubstr("no such file"));
}

TEST(Y4m, GarbageNeverCrashes) {
  ScratchDir dir;
  const std::string path = dir.file("fuzz.y4m");
  std::mt19937 random(7);
  const std::string good =
      "YUV4MPEG2 W4 H2 F25:1 C420\nFRAME\n" + std::string(12, 'p') + "FRAME\n" + std::string(12, 'q');
  for (int round = 0; round < 300; ++round) {
    std::string text = good;
    const int edits = 1 + static_cast<int>(random() % 4);
    for (int e = 0; e < edits; ++e) {
      text[random() % text.size()] = static_cast<char>(random() % 256);
    }
    if (round % 3 == 0) text.resize(random() % text.size());
    test::write_file(path, text);
    auto reader = io::open_y4m_reader(path);
    if (!reader) {
      EXPECT_THAT(reader.error().message, HasSubstr(path));
      continue;
    }
    test::read_all(**reader);
  }
}

TEST(Y4m, WriterLeavesNothingWithoutFinish) {
  ScratchDir dir;
  {
    auto writer = io::open_y4m_writer(dir.file("out.y4m"), {8, 8, ColourModel::Yuv420}, {});
    ASSERT_TRUE(writer) << writer.error().message;
    ASSERT_TRUE((*writer)->write(test::pattern_frame({8, 8, ColourModel::Yuv420}, 0)));
  }
  EXPECT_THAT(dir.entries(), ::testing::IsEmpty());
}

TEST(Y4m, WriterRefusesExistingOutputWithoutForce) {
  ScratchDir dir;
  const std::string path = dir.file("out.y4m");
  test::write_file(path, "keep");
  auto writer = io::open_y4m_writer(path, {8, 8, ColourModel::Yuv420}, {});
  ASSERT_FALSE(writer);
  EXPECT_EQ(writer.error().kind, ErrorKind::BadInput);
  EXPECT_THAT(writer.error().message, HasSubstr(path + ": exists"));
  EXPECT_EQ(test::read_file(path), "keep");
  OutputOptions force;
  force.force = true;
  auto forced = io::open_y4m_writer(path, {8, 8, ColourModel::Yuv420}, force);
  ASSERT_TRUE(forced) << forced.error().message;
  ASSERT_TRUE((*forced)->write(test::pattern_frame({8, 8, ColourModel::Yuv420}, 0)));
  EXPECT_EQ(test::read_file(path), "keep") << "overwritten before finish()";
  ASSERT_TRUE((*forced)->finish());
  EXPECT_EQ(test::read_file(path).substr(0, 9), "YUV4MPEG2");
  EXPECT_THAT(dir.entries(), ::testing::ElementsAre("out.y4m"));
}

TEST(Y4m, WriterRefusesOtherModelsAndWrongFrames) {
  ScratchDir dir;
  auto rgb = io::open_y4m_writer(dir.file("rgb.y4m"), {8, 8, ColourModel::Rgb}, {});
  ASSERT_FALSE(rgb);
  EXPECT_THAT(rgb.error().message, HasSubstr("rgb.y4m"));
  auto writer = io::open_y4m_writer(dir.file("yuv.y4m"), {8, 8, ColourModel::Yuv420}, {});
  ASSERT_TRUE(writer);
  auto wrong = (*writer)->write(test::pattern_frame({8, 6, ColourModel::Yuv420}, 0));
  ASSERT_FALSE(wrong);
  EXPECT_THAT(wrong.error().message, HasSubstr("yuv.y4m"));
}

// ------------------------------------------------------------------ FFmpeg

bool have_ffmpeg() {
  return !std::string(STFX_FFMPEG).empty();
}

std::string ffmpeg(const std::string& arguments) {
  return "'" + std::string(STFX_FFMPEG) + "' -nostdin -y " + arguments;
}

TEST(Y4mFfmpeg, FfmpegY4mEqualsFfmpegRawI420) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg not found";
  for (const std::string size : {"64x48", "33x17"}) {
    ScratchDir dir;
    const std::string y4m = dir.file("ff.y4m");
    const std::string raw = dir.file("ff.yuv");
    const std::string source = "-v error -f lavfi -i testsrc=size=" + size + ":rate=25 -frames:v 5 -pix_fmt yuv420p ";
    auto made = test::run_command(ffmpeg(source + "'" + y4m + "'"));
    ASSERT_EQ(made.exit_code, 0) << made.output;
    made = test::run_command(ffmpeg(source + "-f rawvideo '" + raw + "'"));
    ASSERT_EQ(made.exit_code, 0) << made.output;

    auto ours = io::open_y4m_reader(y4m);
    ASSERT_TRUE(ours) << ours.error().message;
    const int width = std::stoi(size);
    const int height = std::stoi(size.substr(size.find('x') + 1));
    EXPECT_EQ((*ours)->info().format, (FrameFormat{width, height, ColourModel::Yuv420}));
    EXPECT_EQ((*ours)->info().frame_count, 5U);
    auto planar = io::open_planar_yuv_reader(raw, {width, height});
    ASSERT_TRUE(planar) << planar.error().message;
    EXPECT_EQ((*planar)->info().frame_count, 5U);
    const auto from_y4m = test::read_all(**ours);
    test::expect_same_frames(from_y4m, test::read_all(**planar));
    EXPECT_EQ(raw_bytes(from_y4m), test::read_file(raw));
  }
}

TEST(Y4mFfmpeg, FfmpegReadsOurOutput) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg not found";
  const std::vector<std::pair<FrameFormat, std::string>> cases{{{64, 48, ColourModel::Yuv420}, "yuv420p"},
                                                               {{33, 17, ColourModel::Yuv420}, "yuv420p"},
                                                               {{21, 9, ColourModel::Grey}, "gray"}};
  for (const auto& [format, pix_fmt] : cases) {
    ScratchDir dir;
    const std::string path = dir.file("ours.y4m");
    const auto frames = test::pattern_frames(format, 5);
    write_all(path, frames, 29.97);
    auto null = test::run_command(ffmpeg("-i '" + path + "' -f null -"));
    ASSERT_EQ(null.exit_code, 0) << null.output;
    const std::regex frame_report(R"(frame=\s*(\d+))");
    std::string last;
    for (std::sregex_iterator it(null.output.begin(), null.output.end(), frame_report), end; it != end; ++it) {
      last = (*it)[1];
    }
    EXPECT_EQ(last, "5") << null.output;
    EXPECT_THAT(null.output, HasSubstr("29.97 fps"));
    const std::string decoded = dir.file("decoded.raw");
    auto raw =
        test::run_command(ffmpeg("-v error -i '" + path + "' -f rawvideo -pix_fmt " + pix_fmt + " '" + decoded + "'"));
    ASSERT_EQ(raw.exit_code, 0) << raw.output;
    EXPECT_EQ(test::read_file(decoded), raw_bytes(frames)) << format.width << "x" << format.height;
  }
}

}  // namespace
}  // namespace stfx
