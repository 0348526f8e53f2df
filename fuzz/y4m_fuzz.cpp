// libFuzzer harness: the YUV4MPEG2 reader (io/y4m.cpp, through open_reader).
// The input is the whole .y4m file. Properties: never crashes; a rejected
// file gives one BadInput line naming it; an accepted one reads exactly the
// frame count it announced, every frame of the announced format.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "io/format.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace stfx;
  static const std::string path = fuzz::scratch_file("input.y4m");
  fuzz::write_bytes(path, data, size);
  InputOptions options;
  options.format = InputFormat::Y4m;
  auto reader = open_reader(path, options);
  if (!reader) {
    fuzz::check_bad_input(reader.error(), path);
    return 0;
  }
  const StreamInfo info = (*reader)->info();
  if (!info.frame_count || *info.frame_count == 0) fuzz::fail("an accepted y4m file announces no frames");
  if (!(info.fps > 0.0)) fuzz::fail("an accepted y4m file has a frame rate that is not positive");
  Frame frame;
  frame.allocate(info.format);
  std::size_t frames = 0;
  for (;;) {
    auto more = (*reader)->read(frame);
    if (!more) fuzz::fail("a frame of an accepted y4m file does not read: " + more.error().message);
    if (!*more) break;
    if (!(frame.format == info.format)) fuzz::fail("a frame read in another format than announced");
    ++frames;
  }
  if (frames != *info.frame_count) {
    fuzz::fail("read " + std::to_string(frames) + " frames, announced " + std::to_string(*info.frame_count));
  }
  return 0;
}
