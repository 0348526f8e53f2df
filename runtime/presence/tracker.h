// The camera tracker: visitors as the moving blobs of the incoming frames
// (OpenCV MOG2 background subtraction on a downscaled copy, morphological
// clean-up, connected components), with ids kept by nearest-neighbour
// association and positions smoothed between frames.
#pragma once

#include <memory>

#include "core/result.h"
#include "live/presence.h"
#include "presence/presence_settings.h"

namespace stfx {

// Rejects values outside TrackerConfig's documented ranges (BadInput, naming
// the key). The returned provider accepts interleaved frames (grey, RGB,
// RGBA) and YUV 4:2:0 (its luma plane); a change of frame size or model
// restarts the background model.
Result<std::unique_ptr<PresenceProvider>> make_tracker_presence(const TrackerConfig& config);

}  // namespace stfx
