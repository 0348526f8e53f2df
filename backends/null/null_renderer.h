// The null renderer: accepts every call, holds nothing, fills outputs with
// the background. For tests of the plumbing (and a last entry that always opens
// when asked for by name; `auto` never picks it).
#pragma once

#include <memory>

#include "render/renderer.h"

namespace stfx {

std::unique_ptr<Renderer> make_null_renderer();

}  // namespace stfx
