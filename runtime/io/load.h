// Loading a whole input (or a range of it) into a Clip: the offline STV.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>

#include "core/memory_budget.h"
#include "core/result.h"
#include "io/format.h"
#include "stv/clip.h"

namespace stfx {

// --frames A:B, half-open [A, B): "10:20", "10:" (to the end), ":50".
struct FrameRange {
  std::size_t first = 0;
  std::optional<std::size_t> end;
};

Result<FrameRange> parse_frame_range(const std::string& text);

// Frames the range selects from a stream of `available` frames (clipped).
std::size_t frames_selected(const FrameRange& range, std::size_t available);

// The frames `range` selects from `name`'s `available` frames, or BadInput
// naming the real count when the range reaches past the end ("NAME: --frames
// 0:42 reaches past the end: it has 25 frames (0..24)"): never clipped silently.
Result<std::size_t> checked_frames(const FrameRange& range, std::size_t available, const std::string& name);
// "10:20", "10:", ":50" as given.
std::string to_string(const FrameRange& range);

// Bytes a clip of `info` restricted to `range` will take (nullopt on overflow).
std::optional<std::uint64_t> clip_bytes(const StreamInfo& info, const FrameRange& range);

// Reads the frames of `range` from `reader` into a Clip, after checking the
// range (checked_frames) and the whole size against `budget`. A stream that
// decodes fewer frames than it counted is an error naming how many did. `progress(done, total)` is called per frame.
// `order` is the voxel order of the component volumes: Rows for consumers that
// read rows (the volume views, devices), fastest_voxel_order(interpolation,
// channels) for the CPU resampler.
Result<Clip> load_clip(FrameReader& reader, const std::string& name, const FrameRange& range, MemoryBudget& budget,
                       const std::function<void(std::size_t, std::size_t)>& progress = {},
                       VoxelOrder order = VoxelOrder::Rows);

}  // namespace stfx
