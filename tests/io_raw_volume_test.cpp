// Raw single-component volumes with their "id" description (thesis 5.4.1.2,
// Figures 36 and 37).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/format.h"
#include "io/readers_writers.h"
#include "test_support.h"

namespace stfx {
namespace {

using test::ScratchDir;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

// Figure 37, verbatim.
constexpr const char* kFigure37 = "foot\n3\n256\n256\n256\n1.0\n1.0\n1.0\nraw\n";

Frame make_frame(int width, int height, int seed) {
  Frame frame;
  frame.allocate({width, height, ColourModel::Grey});
  for (std::size_t i = 0; i < frame.planes[0].pixels.size(); ++i) {
    frame.planes[0].pixels[i] = static_cast<std::uint8_t>((i * 5 + static_cast<std::size_t>(seed) * 41 + i / 9) & 0xff);
  }
  return frame;
}

std::string volume_bytes(int width, int height, int frames) {
  std::string out;
  for (int t = 0; t < frames; ++t) {
    const Frame frame = make_frame(width, height, t);
    const auto& pixels = frame.planes[0].pixels;
    out.append(reinterpret_cast<const char*>(pixels.data()), pixels.size());
  }
  return out;
}

std::string read_volume(FrameReader& reader) {
  std::string out;
  Frame frame;
  frame.allocate(reader.info().format);
  const std::uint8_t* data = frame.planes[0].pixels.data();
  for (;;) {
    auto got = reader.read(frame);
    EXPECT_TRUE(got) << got.error().message;
    if (!got || !*got) break;
    EXPECT_EQ(frame.planes[0].pixels.data(), data) << "the reader reallocated the caller's plane";
    out.append(reinterpret_cast<const char*>(frame.planes[0].pixels.data()), frame.planes[0].pixels.size());
  }
  return out;
}

// Writes `id` beside a data file of `data_bytes` bytes and expects opening to
// fail as bad input with `text` in the message.
void expect_id_error(const std::string& id, std::size_t data_bytes, const std::string& text) {
  ScratchDir dir;
  const std::string path = dir.file("vol.raw");
  test::write_file(path, std::string(data_bytes, 'x'));
  test::write_file(path + "id", id);
  auto reader = io::open_raw_volume_reader(path);
  ASSERT_FALSE(reader) << "opened: " << id;
  EXPECT_EQ(reader.error().kind, ErrorKind::BadInput);
  EXPECT_THAT(reader.error().message, HasSubstr(text)) << id;
  EXPECT_THAT(reader.error().message, HasSubstr(path)) << id;
  EXPECT_EQ(reader.error().message.find('\n'), std::string::npos);
}

TEST(RawVolume, ReadsFigure37ExampleWithoutBytesPerPixelLine) {
  ScratchDir dir;
  const std::string path = dir.file("foot.raw");
  std::string data(256U * 256U * 256U, '\0');
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>(i % 251);
  test::write_file(path, data);
  test::write_file(path + "id", kFigure37);
  auto reader = open_reader(path, {});  // chosen by the id file beside it
  ASSERT_TRUE(reader) << reader.error().message;
  const StreamInfo& info = (*reader)->info();
  EXPECT_EQ(info.format, (FrameFormat{256, 256, ColourModel::Grey}));
  EXPECT_EQ(info.frame_count, 256U);
  EXPECT_THAT(info.description, HasSubstr("foot"));
  EXPECT_THAT(info.description, HasSubstr("1.0 1.0 1.0"));
  EXPECT_TRUE(read_volume(**reader) == data);
}

TEST(RawVolume, ReadsFigure36FormWithBytesPerPixel) {
  ScratchDir dir;
  const std::string path = dir.file("clip.vol");
  test::write_file(path, volume_bytes(33, 17, 4));
  test::write_file(path + "id", "clip\n3\n1\n33\n17\n4\n1.0\n0.5\n2\nraw\n");
  auto reader = io::open_raw_volume_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().format, (FrameFormat{33, 17, ColourModel::Grey}));
  EXPECT_EQ((*reader)->info().frame_count, 4U);
  EXPECT_THAT((*reader)->info().description, HasSubstr("1.0 0.5 2"));
  EXPECT_TRUE(read_volume(**reader) == volume_bytes(33, 17, 4));
}

TEST(RawVolume, ToleratesCrlfTrailingSpacesAndBlankLines) {
  ScratchDir dir;
  const std::string path = dir.file("v.raw");
  test::write_file(path, volume_bytes(5, 3, 2));
  test::write_file(path + "id", "v \r\n3\t\r\n5\r\n3  \r\n2\r\n1.0\r\n1.0\r\n1.0\r\nraw \r\n\r\n\n  \n");
  auto reader = io::open_raw_volume_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().frame_count, 2U);
  EXPECT_TRUE(read_volume(**reader) == volume_bytes(5, 3, 2));
}

TEST(RawVolume, TwoDimensionalIsOneFrame) {
  ScratchDir dir;
  const std::string path = dir.file("slice.raw");
  test::write_file(path, volume_bytes(7, 6, 1));
  test::write_file(path + "id", "slice\n2\n7\n6\n1\n1\nraw");  // no final newline either
  auto reader = io::open_raw_volume_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().frame_count, 1U);
  EXPECT_TRUE(read_volume(**reader) == volume_bytes(7, 6, 1));
}

TEST(RawVolume, WriterRoundTripAndExactIdText) {
  ScratchDir dir;
  const std::string path = dir.file("out.raw");
  {
    auto writer = io::open_raw_volume_writer(path, {33, 17, ColourModel::Grey}, {});
    ASSERT_TRUE(writer) << writer.error().message;
    for (int t = 0; t < 5; ++t) ASSERT_TRUE((*writer)->write(make_frame(33, 17, t)));
    EXPECT_THAT(dir.entries(), ::testing::Not(::testing::Contains("out.raw")));
    auto done = (*writer)->finish();
    ASSERT_TRUE(done) << done.error().message;
  }
  EXPECT_THAT(dir.entries(), ElementsAre("out.raw", "out.rawid"));
  EXPECT_EQ(test::read_file(path + "id"), "out\n3\n1\n33\n17\n5\n1.0\n1.0\n1.0\nraw\n");
  EXPECT_TRUE(test::read_file(path) == volume_bytes(33, 17, 5));
  auto reader = io::open_raw_volume_reader(path);
  ASSERT_TRUE(reader) << reader.error().message;
  EXPECT_EQ((*reader)->info().frame_count, 5U);
  EXPECT_TRUE(read_volume(**reader) == volume_bytes(33, 17, 5));
}

TEST(RawVolume, WriterLeavesNothingWithoutFinishAndRefusesExisting) {
  ScratchDir dir;
  const std::string path = dir.file("out.raw");
  {
    auto writer = io::open_raw_volume_writer(path, {8, 8, ColourModel::Grey}, {});
    ASSERT_TRUE(writer);
    ASSERT_TRUE((*writer)->write(make_frame(8, 8, 0)));
  }
  EXPECT_THAT(dir.entries(), IsEmpty());
  for (const std::string& existing : {path, path + "id"}) {
    ScratchDir other;
    const std::string target = other.file("out.raw");
    const std::string name = existing == path ? target : target + "id";
    test::write_file(name, "keep");
    auto refused = io::open_raw_volume_writer(target, {8, 8, ColourModel::Grey}, {});
    ASSERT_FALSE(refused);
    EXPECT_THAT(refused.error().message, HasSubstr(name + ": exists"));
    OutputOptions force;
    force.force = true;
    auto writer = io::open_raw_volume_writer(target, {8, 8, ColourModel::Grey}, force);
    ASSERT_TRUE(writer) << writer.error().message;
    ASSERT_TRUE((*writer)->write(make_frame(8, 8, 0)));
    ASSERT_TRUE((*writer)->finish());
    EXPECT_EQ(test::read_file(target + "id"), "out\n3\n1\n8\n8\n1\n1.0\n1.0\n1.0\nraw\n");
  }
}

TEST(RawVolume, WriterRefusesColourAndEmptyVolumes) {
  ScratchDir dir;
  auto rgb = io::open_raw_volume_writer(dir.file("c.raw"), {8, 8, ColourModel::Rgb}, {});
  ASSERT_FALSE(rgb);
  EXPECT_THAT(rgb.error().message, HasSubstr("c.raw"));
  auto writer = io::open_raw_volume_writer(dir.file("e.raw"), {8, 8, ColourModel::Grey}, {});
  ASSERT_TRUE(writer);
  auto done = (*writer)->finish();
  ASSERT_FALSE(done);
  EXPECT_THAT(done.error().message, HasSubstr("no frames"));
  writer->reset();
  EXPECT_THAT(dir.entries(), IsEmpty());
}

TEST(RawVolume, IdProblemsNameTheLine) {
  const std::size_t ok = 4 * 3 * 2;  // data size of the 4x3x2 volume below
  expect_id_error("", ok, "vol.rawid:1: empty id file");
  expect_id_error("\n\n", ok, "vol.rawid:1: empty id file");
  expect_id_error("v\n", ok, "vol.rawid:2: missing line");
  expect_id_error("v\nthree\n4\n3\n2\n1\n1\n1\nraw\n", ok, "vol.rawid:2: dimensionality 'three'");
  expect_id_error("v\n4\n4\n3\n2\n1\n1\n1\n1\n1\n1\nraw\n", ok, "vol.rawid:2: dimensionality 4 is not supported");
  expect_id_error("v\n3\n4\n3\n2\n1.0\n1.0\n1.0\n", ok, "vol.rawid:9: missing line");
  expect_id_error("v\n3\n4\n3\n2\n", ok, "vol.rawid:6: missing line");
  expect_id_error("v\n3\n1\n4\n3\n2\n1\n1\n1\nraw\nextra\n", ok, "vol.rawid:11: unexpected line 'extra'");
  expect_id_error("v\n3\n4\nx3\n2\n1.0\n1.0\n1.0\nraw\n", ok, "vol.rawid:4: height 'x3' is not a positive whole");
  expect_id_error("v\n3\n4\n3\n2.5\n1.0\n1.0\n1.0\nraw\n", ok, "vol.rawid:5: frame count '2.5'");
  expect_id_error("v\n3\n0\n3\n2\n1.0\n1.0\n1.0\nraw\n", ok, "vol.rawid:3: width '0'");
  expect_id_error("v\n3\n-4\n3\n2\n1.0\n1.0\n1.0\nraw\n", ok, "vol.rawid:3: width '-4'");
  expect_id_error("v\n3\n99999\n3\n2\n1.0\n1.0\n1.0\nraw\n", ok, "vol.rawid:3: width 99999 is above the limit");
  expect_id_error("v\n3\n4\n3\n2\nNaN\n1.0\n1.0\nraw\n", ok, "vol.rawid:6: spacing 'NaN' is not a positive finite");
  expect_id_error("v\n3\n4\n3\n2\n1.0\ninf\n1.0\nraw\n", ok, "vol.rawid:7: spacing 'inf'");
  expect_id_error("v\n3\n4\n3\n2\n1.0\n1.0\n-1\nraw\n", ok, "vol.rawid:8: spacing '-1'");
  expect_id_error("v\n3\n4\n3\n2\n1.0\n1.0\n0\nraw\n", ok, "vol.rawid:8: spacing '0'");
  expect_id_error("v\n3\n4\n3\n2\n1.0\n\n1.0\nraw\n", ok, "vol.rawid:7: spacing an empty line");
  expect_id_error("v\n3\n4\n3\n2\n1.0\n1.0\n1.0\nascii\n", ok, "vol.rawid:9: data format 'ascii' is not supported");
  expect_id_error("\n3\n4\n3\n2\n1.0\n1.0\n1.0\nraw\n", ok, "vol.rawid:1: the image name is empty");
  expect_id_error("v\n3\n2\n4\n3\n2\n1.0\n1.0\n1.0\nraw\n", ok * 2,
                  "vol.rawid:3: 2 bytes per pixel (16-bit) is not supported yet");
  expect_id_error("v\n3\n3\n4\n3\n2\n1.0\n1.0\n1.0\nraw\n", ok, "vol.rawid:3: bytes per pixel must be 1, not '3'");
  expect_id_error(std::string(70000, '1'), ok, "vol.rawid: 70000 bytes is too large");
}

TEST(RawVolume, DataSizeMustMatchTheId) {
  const std::string id = "v\n3\n4\n3\n2\n1.0\n1.0\n1.0\nraw\n";
  ScratchDir dir;
  const std::string path = dir.file("vol.raw");
  test::write_file(path, std::string(23, 'x'));
  test::write_file(path + "id", id);
  auto reader = io::open_raw_volume_reader(path);
  ASSERT_FALSE(reader);
  EXPECT_EQ(reader.error().kind, ErrorKind::BadInput);
  EXPECT_THAT(reader.error().message, HasSubstr(path + ": 23 bytes, but " + path + "id describes 4x3x2"));
  EXPECT_THAT(reader.error().message, HasSubstr("(24 bytes)"));
  // A frame count that overflows the size computation.
  expect_id_error("v\n3\n32768\n32768\n9223372036854775807\n1\n1\n1\nraw\n", 10, "overflows");
  expect_id_error("v\n3\n32768\n32768\n99999999999999999999\n1\n1\n1\nraw\n", 10, "vol.rawid:5: frame count");
}

TEST(RawVolume, MissingFiles) {
  ScratchDir dir;
  const std::string path = dir.file("vol.raw");
  auto no_id = io::open_raw_volume_reader(path);
  ASSERT_FALSE(no_id);
  EXPECT_EQ(no_id.error().kind, ErrorKind::BadInput);
  EXPECT_THAT(no_id.error().message, HasSubstr(path + "id: no such file"));
  test::write_file(path + "id", kFigure37);
  auto no_data = io::open_raw_volume_reader(path);
  ASSERT_FALSE(no_data);
  EXPECT_THAT(no_data.error().message, HasSubstr(path + ": no such file"));
}

}  // namespace
}  // namespace stfx
