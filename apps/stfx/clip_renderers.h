// The renderers an offline command samples a clip through: opened from the
// table by name before anything is loaded (a refusal costs nothing), one per
// component of the clip (three for YUV: Y, U, V), then given the loaded
// components (Renderer::adopt: the software renderer keeps the memory, a
// device copies it in).
//
// Ownership: ClipRenderers owns its renderers; borrowed() lends them for as
// long as it lives.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/result.h"
#include "render/renderer.h"
#include "stv/clip.h"

namespace stfx::cli {

struct ClipRenderers {
  std::vector<std::unique_ptr<Renderer>> components;
  // The name the renderers were opened by, `auto` resolved to the entry it
  // chose (options kept): what more renderers of the same kind are opened by.
  std::string kind;

  [[nodiscard]] Renderer& first() const { return *components.front(); }
  [[nodiscard]] std::vector<Renderer*> borrowed() const;
};

// One renderer by `name` as --renderer takes it (an entry, options after
// '?', or auto: the choice is logged with what was passed over).
Result<std::unique_ptr<Renderer>> open_logged_renderer(const std::string& name);

// `planes` renderers of one kind, the first by open_logged_renderer(name).
Result<ClipRenderers> open_clip_renderers(const std::string& name, int planes);

// Hands clip.components[k] to renderer k (the clip keeps only its format).
Result<void> hand_over(Clip& clip, ClipRenderers& renderers);

}  // namespace stfx::cli
