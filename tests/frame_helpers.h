// Frames for the format tests: a deterministic pattern, reading a whole
// stream, writing a list, comparing.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "io/format.h"

namespace stfx::test {

// Every plane filled with a pattern that differs per plane and per seed.
inline Frame pattern_frame(const FrameFormat& format, int seed) {
  Frame frame;
  frame.allocate(format);
  for (int p = 0; p < format.plane_count(); ++p) {
    Image& plane = frame.planes[static_cast<std::size_t>(p)];
    for (std::size_t i = 0; i < plane.pixels.size(); ++i) {
      plane.pixels[i] = static_cast<std::uint8_t>(
          (i * 7 + static_cast<std::size_t>(p) * 50 + static_cast<std::size_t>(seed) * 31 + i / 13) & 0xff);
    }
  }
  return frame;
}

inline std::vector<Frame> pattern_frames(const FrameFormat& format, int count) {
  std::vector<Frame> frames;
  for (int i = 0; i < count; ++i) frames.push_back(pattern_frame(format, i));
  return frames;
}

// Reads frames until the end, each into a fresh Frame.
inline std::vector<Frame> read_all(FrameReader& reader) {
  std::vector<Frame> frames;
  for (;;) {
    Frame frame;
    frame.allocate(reader.info().format);
    auto got = reader.read(frame);
    EXPECT_TRUE(got) << got.error().message;
    if (!got || !*got) break;
    frames.push_back(std::move(frame));
  }
  return frames;
}

// Writes every frame, then finishes (asserting each step).
inline void write_frames(FrameWriter& writer, const std::vector<Frame>& frames) {
  for (const Frame& frame : frames) {
    auto written = writer.write(frame);
    ASSERT_TRUE(written) << written.error().message;
  }
  auto finished = writer.finish();
  ASSERT_TRUE(finished) << finished.error().message;
}

// A grey clip of `count` frames of w x h, pixel (x, y) of frame t being
// level(x, y, t), written to `path` (a pattern or a video); returns `path`.
template <typename Level>
std::string write_grey_clip(const std::string& path, int w, int h, int count, Level level) {
  std::vector<Frame> frames;
  for (int t = 0; t < count; ++t) {
    Frame frame;
    frame.allocate({w, h, ColourModel::Grey});
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) frame.planes[0].row(y)[x] = static_cast<std::uint8_t>(level(x, y, t));
    }
    frames.push_back(std::move(frame));
  }
  OutputOptions options;
  options.frame_count = frames.size();
  auto writer = open_writer(path, frames.front().format, options);
  EXPECT_TRUE(writer) << writer.error().message;
  if (writer) write_frames(**writer, frames);
  return path;
}

inline void expect_same_pixels(const Frame& a, const Frame& b) {
  ASSERT_EQ(a.format, b.format);
  for (int p = 0; p < a.format.plane_count(); ++p) {
    EXPECT_EQ(a.planes[static_cast<std::size_t>(p)].pixels, b.planes[static_cast<std::size_t>(p)].pixels)
        << "plane " << p;
  }
}

inline void expect_same_frames(const std::vector<Frame>& actual, const std::vector<Frame>& expected) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t i = 0; i < actual.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    expect_same_pixels(actual[i], expected[i]);
  }
}

}  // namespace stfx::test
