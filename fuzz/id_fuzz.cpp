// libFuzzer harness: raw volumes and their description files DATA+"id"
// (io/raw_volume.cpp, thesis 5.4.1.2, through open_reader). The input is the
// id file's text, then optionally a NUL byte and the raw data (so the seeds
// can hold volumes whose size matches their description). Properties: never
// crashes; a rejected volume gives one BadInput line naming the data or the
// id file; an accepted one reads exactly width x height x frames bytes.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "fuzz_support.h"
#include "io/format.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace stfx;
  static const std::string path = fuzz::scratch_file("volume.raw");
  static const std::string id_path = path + "id";
  const auto* nul = static_cast<const std::uint8_t*>(std::memchr(data, 0, size));
  const std::size_t id_size = nul != nullptr ? static_cast<std::size_t>(nul - data) : size;
  fuzz::write_bytes(id_path, data, id_size);
  if (nul != nullptr) {
    fuzz::write_bytes(path, nul + 1, size - id_size - 1);
  } else {
    fuzz::remove_file(path);  // the id alone: "no such file" for the data must be clean too
  }
  InputOptions options;
  options.format = InputFormat::Raw;
  auto reader = open_reader(path, options);
  if (!reader) {
    // Problems of the description name the id file, those of the data the
    // data file; the id path starts with the data path.
    fuzz::check_bad_input(reader.error(), path);
    return 0;
  }
  const StreamInfo info = (*reader)->info();
  if (info.format.model != ColourModel::Grey) fuzz::fail("a raw volume read as colour");
  if (!info.frame_count || *info.frame_count == 0) fuzz::fail("an accepted raw volume announces no frames");
  const std::size_t data_bytes = size - id_size - 1;
  const std::size_t frame_bytes = static_cast<std::size_t>(info.format.width) * info.format.height;
  if (frame_bytes * *info.frame_count != data_bytes) fuzz::fail("the announced size is not the data's size");
  Frame frame;
  frame.allocate(info.format);
  std::size_t frames = 0;
  std::size_t offset = 0;
  for (;;) {
    auto more = (*reader)->read(frame);
    if (!more) fuzz::fail("a frame of an accepted raw volume does not read: " + more.error().message);
    if (!*more) break;
    // The pixels are the file's bytes, frame after frame.
    if (std::memcmp(frame.planes[0].pixels.data(), nul + 1 + offset, frame_bytes) != 0) {
      fuzz::fail("frame " + std::to_string(frames) + " is not the data's bytes");
    }
    offset += frame_bytes;
    ++frames;
  }
  if (frames != *info.frame_count) fuzz::fail("read another frame count than announced");
  return 0;
}
