// libFuzzer harness: the seeds that choose an object (segment/seeds.h).
// The first byte picks the option, the rest is its text. Properties: never
// crashes; a rejected seed gives one BadInput line starting with the option
// and its quoted text; an accepted one, written back as x,y[,w,h]@t, parses
// to the same seed, and checking it against a clip gives either nothing or
// one such line.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "segment/seeds.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace stfx;
  if (size == 0) return 0;
  static const char* const kOptions[] = {"--box", "--point", "--exclude-box", "--exclude-point"};
  const std::string option = kOptions[data[0] % 4];
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  auto seed = parse_seed(option, text);
  if (!seed) {
    fuzz::check_bad_input(seed.error(), option + " '");
    return 0;
  }
  const bool box = seed->kind == Seed::Kind::Box;
  const std::string written = std::to_string(seed->x) + "," + std::to_string(seed->y) +
                              (box ? "," + std::to_string(seed->width) + "," + std::to_string(seed->height) : "") +
                              "@" + std::to_string(seed->frame);
  auto again = parse_seed(option, written);
  if (!again) fuzz::fail("an accepted seed written back does not parse: " + written);
  if (again->x != seed->x || again->y != seed->y || again->width != seed->width || again->height != seed->height ||
      again->frame != seed->frame || again->positive != seed->positive || again->kind != seed->kind) {
    fuzz::fail("the seed does not read back: " + written);
  }
  for (const SeedClip clip : {SeedClip{320, 180, 40}, SeedClip{1, 1, 1}, SeedClip{65535, 65535, 100000}}) {
    auto checked = check_seed(*seed, clip);
    if (!checked) fuzz::check_bad_input(checked.error(), option + " '");
  }
  return 0;
}
