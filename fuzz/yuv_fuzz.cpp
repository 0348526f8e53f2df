// libFuzzer harness: headerless YUV 4:2:0, planar (standard QCIF .qcif,
// --format qcif/yuv420 with --yuv WxH) and separated (NAME.y, NAME.u, NAME.v,
// thesis 5.4.1.3), through open_reader (io/yuv_files.cpp).
//
// The input: byte 0 picks the case, bytes 1 and 2 the frame size (1..64 per
// side, odd sizes included: their chroma planes round up), bytes 3 and 4 how
// the rest is split between .y, .u and .v; the rest is the file contents.
// Properties: never crashes; a rejected input gives one BadInput line naming
// a file; an accepted one reads back exactly the files' bytes, plane by plane.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_support.h"
#include "io/format.h"

namespace {

enum Case : std::uint8_t {
  kQcifSized,      // --format qcif --yuv WxH
  kQcifStandard,   // NAME.qcif: 176x144
  kPlanarSized,    // --format yuv420 --yuv WxH
  kSeparatedGrey,  // NAME.y alone
  kSeparated,      // NAME.y, NAME.u, NAME.v
  kSeparatedHalf,  // NAME.y and NAME.u only: must be refused
  kCaseCount
};

struct Part {
  const std::uint8_t* data;
  std::size_t size;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace stfx;
  if (size < 5) return 0;
  static const std::string dir = fuzz::scratch_dir();
  const auto which = static_cast<Case>(data[0] % kCaseCount);
  const Size2 frame_size{1 + (data[1] & 63), 1 + (data[2] & 63)};
  const std::uint8_t* payload = data + 5;
  const std::size_t bytes = size - 5;

  std::string path;
  std::vector<Part> files;  // the contents of the file(s) read, in plane order
  InputOptions options;
  switch (which) {
    case kQcifSized:
    case kQcifStandard:
    case kPlanarSized:
      path = dir + (which == kQcifStandard ? "/input.qcif" : "/input.bin");
      fuzz::write_bytes(path, payload, bytes);
      files.push_back({payload, bytes});
      options.format = which == kPlanarSized ? InputFormat::Yuv420 : InputFormat::Qcif;
      if (which == kQcifStandard) options.format = InputFormat::Auto;
      if (which != kQcifStandard) options.yuv_size = frame_size;
      break;
    case kSeparatedGrey:
    case kSeparated:
    case kSeparatedHalf: {
      path = dir + "/input.y";
      const std::size_t y = which == kSeparatedGrey ? bytes : bytes * data[3] / 255;
      const std::size_t u = which == kSeparatedGrey ? 0 : (bytes - y) * data[4] / 255;
      const std::array<Part, 3> parts{Part{payload, y}, Part{payload + y, u}, Part{payload + y + u, bytes - y - u}};
      const std::array<const char*, 3> names{"/input.y", "/input.u", "/input.v"};
      const int written = which == kSeparatedGrey ? 1 : (which == kSeparated ? 3 : 2);
      for (int i = 0; i < 3; ++i) {
        if (i < written) {
          fuzz::write_bytes(dir + names[i], parts[i].data, parts[i].size);
          files.push_back(parts[i]);
        } else {
          fuzz::remove_file(dir + names[i]);
        }
      }
      options.yuv_size = frame_size;
      break;
    }
    case kCaseCount:
      return 0;
  }

  auto reader = open_reader(path, options);
  if (!reader) {
    // Every file of a case has `dir` then "/input." in its name.
    fuzz::check_bad_input(reader.error(), dir + "/input.");
    return 0;
  }
  if (which == kSeparatedHalf) fuzz::fail("separated YUV with .u but no .v was accepted");
  const StreamInfo info = (*reader)->info();
  if (!info.frame_count || *info.frame_count == 0) fuzz::fail("accepted with no frames");
  const bool grey = which == kSeparatedGrey;
  if (info.format.model != (grey ? ColourModel::Grey : ColourModel::Yuv420)) fuzz::fail("wrong colour model");
  const bool separated = which >= kSeparatedGrey;

  Frame frame;
  frame.allocate(info.format);
  std::size_t frames = 0;
  std::size_t offset = 0;  // planar: into the one file
  for (;;) {
    auto more = (*reader)->read(frame);
    if (!more) fuzz::fail("a frame of an accepted input does not read: " + more.error().message);
    if (!*more) break;
    for (int p = 0; p < info.format.plane_count(); ++p) {
      const auto& pixels = frame.planes[static_cast<std::size_t>(p)].pixels;
      const Part& file = files[separated ? static_cast<std::size_t>(p) : 0];
      const std::size_t at = separated ? frames * pixels.size() : offset;
      if (at + pixels.size() > file.size || std::memcmp(pixels.data(), file.data + at, pixels.size()) != 0) {
        fuzz::fail("frame " + std::to_string(frames) + " plane " + std::to_string(p) + " is not the file's bytes");
      }
      offset += pixels.size();
    }
    ++frames;
  }
  if (frames != *info.frame_count) fuzz::fail("read another frame count than announced");
  // Every byte belongs to a frame: headerless files hold whole frames only.
  for (int p = 0; p < (separated ? info.format.plane_count() : 1); ++p) {
    const std::size_t used = separated ? frames * frame.planes[static_cast<std::size_t>(p)].pixels.size() : offset;
    if (used != files[static_cast<std::size_t>(p)].size) fuzz::fail("bytes left over after the last frame");
  }
  return 0;
}
