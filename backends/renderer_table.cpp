#include <string>

#include "gles/gles_renderer.h"
#include "null/null_renderer.h"
#include "renderer.h"
#include "software/software_renderer.h"

namespace stfx {

const std::vector<RendererEntry>& renderer_table() {
  static const std::vector<RendererEntry> table = {
      {"gles", "EGL + OpenGL ES 3 on the GPU (headless or on a window)", [] { return open_gles_renderer(); }},
      {"software", "the CPU resampler, every core (always available)",
       []() -> Result<std::unique_ptr<Renderer>> { return make_software_renderer(); }},
      {"null", "draws nothing (tests of the plumbing; never chosen by auto)",
       []() -> Result<std::unique_ptr<Renderer>> { return make_null_renderer(); }},
  };
  return table;
}

Result<RendererChoice> open_renderer(const std::string& name) {
  RendererChoice choice;
  if (name != "auto") {
    for (const RendererEntry& entry : renderer_table()) {
      if (name != entry.name) continue;
      auto renderer = entry.open();
      if (!renderer)
        return bad_input(std::string("renderer ") + entry.name + " is not available: " + renderer.error().message);
      choice.renderer = std::move(renderer.value());
      return choice;
    }
    std::string known;
    for (const RendererEntry& entry : renderer_table()) known += std::string(known.empty() ? "" : ", ") + entry.name;
    return bad_input("unknown renderer \"" + name + "\" (expected auto, " + known + ")");
  }
  for (const RendererEntry& entry : renderer_table()) {
    if (std::string(entry.name) == "null") continue;
    auto renderer = entry.open();
    if (renderer) {
      choice.renderer = std::move(renderer.value());
      return choice;
    }
    choice.passed_over.push_back(std::string(entry.name) + ": " + renderer.error().message);
  }
  std::string reasons;
  for (const std::string& r : choice.passed_over) reasons += (reasons.empty() ? "" : "; ") + r;
  return bad_input("no renderer is available (" + reasons + ")");
}

}  // namespace stfx
