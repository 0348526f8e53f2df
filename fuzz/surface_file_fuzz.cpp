// libFuzzer harness: surface files (geometry/surface_file.h).
// Properties: never crashes; a rejected file gives one BadInput line naming
// the file; an accepted one formats, reads back and formats to the same
// text, and its surfaces evaluate to the same points (or none) both times.
// The file's folder does not exist: maps and meshes it names resolve to
// nothing unless absolute.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.h"
#include "geometry/surface_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace stfx;
  const std::string name = "/nonexistent-stfx-fuzz/fuzz.toml";
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  MemoryBudget budget(std::uint64_t{1} << 28);
  auto file = parse_surface_file(text, name, budget);
  if (!file) {
    fuzz::check_bad_input(file.error(), name);
    return 0;
  }
  if (file->surfaces.empty()) fuzz::fail("a surface file was accepted with no surfaces");
  const std::string formatted = format_surface_file(*file);
  auto again = parse_surface_file(formatted, name, budget);
  if (!again) fuzz::fail("the formatted surfaces do not parse: " + again.error().message + "\n" + formatted);
  if (format_surface_file(*again) != formatted) fuzz::fail("formatting is not stable");
  const VolumeExtent extent{64, 48, 32};
  for (std::size_t k = 0; k < file->surfaces.size(); ++k) {
    for (const double u : {0.0, 0.37, 1.0}) {
      const auto a = evaluate(file->surfaces[k], extent, u, 0.61);
      const auto b = evaluate(again->surfaces[k], extent, u, 0.61);
      if (a.has_value() != b.has_value()) fuzz::fail("surface " + std::to_string(k) + " lost or gained a point");
      // NaN compares unequal to itself: both NaN is the same point.
      const auto same = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
      if (a && !(same(a->x, b->x) && same(a->y, b->y) && same(a->z, b->z))) {
        fuzz::fail("surface " + std::to_string(k) + " does not read back to the same points");
      }
    }
  }
  return 0;
}
