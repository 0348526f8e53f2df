// stfx render INPUT --object MASK --object-effect EFFECT -o OUTPUT: an
// effect on one object (segment/object_effect.h) while the rest of the clip
// plays on, one output frame per input frame.
#pragma once

#include <string>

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
  int threads = 0;
  bool force = false;
  bool progress = false;
  std::string codec;
  int crf = -1;
  InputArguments in;
};

int run_object_render(const ObjectRenderArguments& args);

}  // namespace stfx::cli
