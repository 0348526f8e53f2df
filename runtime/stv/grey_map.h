// A single-channel map with values normalised to [0, 1]: the time-map
// effect's delay map (8-bit, 16-bit and float images all arrive like this).
#pragma once

#include <vector>

namespace stfx {

struct GreyMap {
  int width = 0;
  int height = 0;
  std::vector<float> values;  // row-major
};

}  // namespace stfx
