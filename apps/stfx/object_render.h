// stfx render INPUT --object MASK --object-effect EFFECT -o OUTPUT: an
// effect on one object (segment/object_effect.h) while the rest of the clip
// plays on, one output frame per input frame.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cli_common.h"

namespace stfx::cli {

struct ObjectRenderArguments {
  std::string input;
  std::string output;
  std::string mask;
  std::string effect;
  std::string frames;
  std::string camera = "auto";  // auto | fixed | moving
  int feather = 1;
  std::string renderer;  // --renderer: what surface:FILE samples the clip and the mask through
  int threads = 0;
  bool force = false;
  bool progress = false;
  std::string codec;
  int crf = -1;
  InputArguments in;
};

int run_object_render(const ObjectRenderArguments& args);

// An object's mask for `clip` (stfx segment's, or any grey video or
// sequence): one byte per luma pixel per frame, rows packed; BadInput
// naming `mask_path` when its size or frame count is not the clip's
// (`frames`: the --frames given, for the message).
Result<std::vector<std::uint8_t>> load_object_mask(const std::string& mask_path, const std::string& frames,
                                                   const Clip& clip, MemoryBudget& budget);

}  // namespace stfx::cli
