// virtual:NAME — procedural scenes, no files or devices needed (NAME: shapes,
// walker, noise; see virtual_scenes.h).
//
//   size=WxH    frame size (default 640x360; 16..7680 x 16..4320)
//   fps=F       rate of the timestamps and of scene time (default 30; 0.1..1000)
//   seed=N      which variant of the scene (default 1); same seed, same frames
//   frames=N    end after N frames (default 0: endless)
//
// Ownership: open_virtual_source() transfers the source to the caller.
#pragma once

#include <cstdint>
#include <memory>

#include "core/result.h"
#include "io/format.h"
#include "source_spec.h"
#include "virtual/virtual_scenes.h"

namespace stfx::capture {

struct VirtualSourceOptions {
  VirtualScene scene = VirtualScene::Shapes;
  Size2 size{640, 360};
  double fps = 30.0;
  std::uint64_t seed = 1;
  std::uint64_t frames = 0;  // 0: endless
};

// Checks the scene name and every parameter (used by parse_source_spec too).
Result<VirtualSourceOptions> virtual_source_options(const SourceSpec& spec);

// SourceOpenOptions::size draws the scene at that size directly (a scene has
// no native size, so there is nothing to scale).
Result<std::unique_ptr<FrameSource>> open_virtual_source(const SourceSpec& spec, const SourceOpenOptions& options);

}  // namespace stfx::capture
