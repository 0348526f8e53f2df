#include "clip_renderers.h"

#include <spdlog/spdlog.h>

#include "renderer_table.h"

namespace stfx::cli {

std::vector<Renderer*> ClipRenderers::borrowed() const {
  std::vector<Renderer*> out;
  out.reserve(components.size());
  for (const auto& renderer : components) out.push_back(renderer.get());
  return out;
}

Result<ClipRenderers> open_clip_renderers(const std::string& name, int planes) {
  auto choice = open_renderer(name);
  if (!choice) return choice.error();
  if (name == "auto") {
    std::string passed;
    for (const std::string& reason : choice->passed_over) passed += "; " + reason;
    spdlog::info("renderer {} chosen{}", choice->renderer->name(),
                 passed.empty() ? "" : " (passed over: " + passed.substr(2) + ")");
  }
  ClipRenderers renderers;
  // The further components on the same kind (and options) as the first.
  const std::string same = name == "auto" ? std::string(choice->renderer->name()) : name;
  renderers.components.push_back(std::move(choice->renderer));
  for (int k = 1; k < planes; ++k) {
    auto more = open_renderer(same);
    if (!more) return more.error();
    renderers.components.push_back(std::move(more->renderer));
  }
  return renderers;
}

Result<void> hand_over(Clip& clip, ClipRenderers& renderers) {
  if (clip.components.size() != renderers.components.size()) {
    return internal_error("one renderer per component of " + clip.source);
  }
  for (std::size_t k = 0; k < clip.components.size(); ++k) {
    STFX_TRY(renderers.components[k]->adopt(std::move(clip.components[k])));
  }
  clip.components.clear();
  return {};
}

}  // namespace stfx::cli
