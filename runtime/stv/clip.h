// A loaded spatio-temporal volume with its colour model: one Volume for an
// interleaved source (grey/RGB/RGBA), three (Y, U, V) for a YUV 4:2:0 source.
#pragma once

#include <string>
#include <vector>

#include "stv/frame.h"
#include "stv/volume.h"

namespace stfx {

struct Clip {
  FrameFormat format;  // of one input frame
  double fps = 25.0;
  std::vector<Volume> components;  // format.plane_count() volumes, same depth
  std::string source;              // for messages

  [[nodiscard]] int depth() const { return components.empty() ? 0 : static_cast<int>(components[0].size()); }
};

}  // namespace stfx
