// Reads a time map: any image OpenImageIO reads, 8-bit, 16-bit or float, as
// one channel normalised to [0, 1] (integer formats by their full range,
// float values clamped). A colour image is reduced to its BT.601 luma.
#pragma once

#include <string>

#include "core/memory_budget.h"
#include "core/result.h"
#include "stv/grey_map.h"

namespace stfx {

Result<GreyMap> load_map_image(const std::string& path, MemoryBudget& budget);

}  // namespace stfx
