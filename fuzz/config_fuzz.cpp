// libFuzzer harness: a piece's TOML config (control/config.h, parse_config:
// what `stfx config check` and `stfx run` read, toml++ underneath).
// Properties: never crashes; a rejected config gives one BadInput line
// naming the file; an accepted one dumps to TOML that parses again and dumps
// to the same text (dump_config's promise: "parsing it again gives the same
// Config").
#include <cstddef>
#include <cstdint>
#include <string>

#include "control/config.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace stfx;
  // An absolute name: relative paths in the config resolve against /fuzz,
  // never against the fuzzer's working folder.
  const std::string name = "/fuzz/piece.toml";
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto config = parse_config(text, name);
  if (!config) {
    fuzz::check_bad_input(config.error(), name);
    return 0;
  }
  if (config->scenes.empty()) fuzz::fail("a config was accepted without scenes");
  const std::string dumped = dump_config(*config);
  auto again = parse_config(dumped, name);
  if (!again) fuzz::fail("the dump does not parse: " + again.error().message + "\n--- dump:\n" + dumped);
  const std::string redumped = dump_config(*again);
  if (redumped != dumped)
    fuzz::fail("the dump of the dump differs:\n--- first:\n" + dumped + "--- second:\n" + redumped);
  return 0;
}
