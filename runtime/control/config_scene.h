// Internal to config_parse: reading one [[scene]] table (planes, time map,
// Liquid Time, animation tracks). Not part of the public API.
#pragma once

#include <cstddef>

#include <toml++/toml.h>

#include "control/config.h"
#include "core/result.h"
#include "core/toml_reader.h"

namespace stfx::toml_reading {

// Clamps the defaults that depend on the buffer's length into their ranges
// (liquid and surface depth, the echo's spacing), before a scene is read.
void fit_defaults_to_buffer(int buffer_frames, SceneConfig& scene);

// Reads scene number `index` (0-based) into `scene`, which holds the defaults.
// `buffer_frames` bounds the delays (liquid.depth is 0..buffer_frames - 1).
Result<void> read_scene(const Context& ctx, const toml::table& table, std::size_t index, int buffer_frames,
                        SceneConfig& scene);

}  // namespace stfx::toml_reading
