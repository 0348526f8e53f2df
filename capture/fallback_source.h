// The wrapper behind make_fallback_source (sources.h): plays the primary until
// it fails or ends, then the fallback, with timestamps that carry on.
//
// Ownership: takes both sources.
#pragma once

#include <memory>

#include "live/frame_source.h"

namespace stfx::capture {

std::unique_ptr<FrameSource> make_fallback(std::unique_ptr<FrameSource> primary, std::unique_ptr<FrameSource> fallback);

}  // namespace stfx::capture
