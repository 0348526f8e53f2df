// libFuzzer harness: the thesis's plane files (geometry/plane_file.h).
// Properties: never crashes; a rejected file gives one BadInput line naming
// the file; an accepted one formats and reads back to exactly the same planes
// (format_plane_file writes the shortest text that reads back exactly).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.h"
#include "geometry/plane_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace stfx;
  const std::string name = "fuzz.plane";
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto planes = parse_plane_file(text, name);
  if (!planes) {
    fuzz::check_bad_input(planes.error(), name);
    return 0;
  }
  if (planes->empty()) fuzz::fail("a plane file was accepted with no planes");
  const std::string formatted = format_plane_file(*planes);
  auto again = parse_plane_file(formatted, name);
  if (!again) fuzz::fail("the formatted planes do not parse: " + again.error().message + "\n" + formatted);
  if (again->size() != planes->size()) fuzz::fail("the formatted planes read back to another count");
  for (std::size_t k = 0; k < planes->size(); ++k) {
    if (!((*planes)[k] == (*again)[k])) fuzz::fail("plane " + std::to_string(k) + " does not read back exactly");
  }
  if (format_plane_file(*again) != formatted) fuzz::fail("formatting is not stable");
  return 0;
}
