// The software renderer: the STV in main memory (the foundation's ring
// Volume) sampled by the CPU resampler.
#pragma once

#include <memory>

#include "renderer.h"

namespace stfx {

std::unique_ptr<Renderer> make_software_renderer();

}  // namespace stfx
