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

Result<std::unique_ptr<Renderer>> open_logged_renderer(const std::string& name) {
  auto choice = open_renderer(name);
  if (!choice) return choice.error();
  if (name == "auto") {
    std::string passed;
    for (const std::string& reason : choice->passed_over) passed += "; " + reason;
    spdlog::info("renderer {} chosen{}", choice->renderer->name(),
                 passed.empty() ? "" : " (passed over: " + passed.substr(2) + ")");
  }
  return std::move(choice->renderer);
}

Result<ClipRenderers> open_clip_renderers(const std::string& name, int planes) {
  auto first = open_logged_renderer(name);
  if (!first) return first.error();
  ClipRenderers renderers;
  renderers.kind = name == "auto" ? std::string((*first)->name()) : name;
  renderers.components.push_back(std::move(first.value()));
  for (int k = 1; k < planes; ++k) {
    auto more = open_renderer(renderers.kind);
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
