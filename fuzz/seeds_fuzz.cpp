// libFuzzer harness: the seeds that choose an object (segment/seeds.h) and
// the effects applied to it (segment/object_effect.h). The first byte picks
// the option, the rest is its text. Properties: never crashes; a rejected
// seed or effect gives one BadInput line starting with the option and its
// quoted text; an accepted seed, written back as x,y[,w,h]@t, parses to the
// same seed, and checking it against a clip gives either nothing or one
// such line; an accepted effect's layers, for any frame of a few clips, are
// at most kMaxObjectLayers, oldest first, from the object's own frames, at
// opacities in (0, 1]. A seeds file (segment/seeds.h) is rejected with one
// BadInput line starting with its name, or read back alike from the text
// seeds_file_text() writes of it.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "segment/object_effect.h"
#include "segment/seeds.h"

namespace {

void check_effect(const std::string& text) {
  using namespace stfx;
  auto effect = parse_object_effect(text);
  if (!effect) {
    fuzz::check_bad_input(effect.error(), "--object-effect '");
    return;
  }
  for (const ObjectSpan span :
       {ObjectSpan{-1, -1, 10}, ObjectSpan{0, 0, 1}, ObjectSpan{3, 40, 60}, ObjectSpan{0, 99999, 100000}}) {
    auto checked = check_object_effect(*effect, span);
    if (!checked) fuzz::check_bad_input(checked.error(), "--object-effect '");
    for (const int k : {0, 1, 7, 39, 40, 59, span.depth - 1}) {
      if (k < 0) continue;
      ObjectLayer layers[kMaxObjectLayers];
      const int count = object_layers(*effect, span, k, layers);
      if (count < 0 || count > kMaxObjectLayers) fuzz::fail("layer count out of range: " + text);
      for (int i = 0; i < count; ++i) {
        if (layers[i].source < span.first || layers[i].source > span.last)
          fuzz::fail("a layer outside the object: " + text);
        if (!(layers[i].opacity > 0 && layers[i].opacity <= 1))
          fuzz::fail("a layer's opacity is out of (0, 1]: " + text);
        if (i > 0 && layers[i].opacity < layers[i - 1].opacity) fuzz::fail("layers are not oldest first: " + text);
      }
      (void)frame_unchanged(*effect, span, k);
    }
  }
}

void check_seeds_file(const std::string& text) {
  using namespace stfx;
  auto seeds = parse_seeds_file("f.seeds", text);
  if (!seeds) {
    fuzz::check_bad_input(seeds.error(), "f.seeds:");
    return;
  }
  const std::string written = seeds_file_text(*seeds);
  auto again = parse_seeds_file("f.seeds", written);
  if (!again || again->size() != seeds->size()) fuzz::fail("a seeds file written back does not parse: " + written);
  for (std::size_t k = 0; k < seeds->size(); ++k) {
    const Seed& a = (*seeds)[k];
    const Seed& b = (*again)[k];
    if (a.x != b.x || a.y != b.y || a.width != b.width || a.height != b.height || a.frame != b.frame ||
        a.positive != b.positive || a.kind != b.kind) {
      fuzz::fail("a seeds file does not read back: " + written);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace stfx;
  if (size == 0) return 0;
  static const char* const kOptions[] = {"--box",           "--point",         "--exclude-box",
                                         "--exclude-point", "--object-effect", "--seeds"};
  const std::string option = kOptions[data[0] % 6];
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  if (option == "--object-effect") {
    check_effect(text);
    return 0;
  }
  if (option == "--seeds") {
    check_seeds_file(text);
    return 0;
  }
  auto seed = parse_seed(option, text);
  if (!seed) {
    fuzz::check_bad_input(seed.error(), option + " '");
    return 0;
  }
  if (seed_option(*seed) != option) fuzz::fail("an accepted seed names another option: " + text);
  const std::string written = seed_text(*seed);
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
