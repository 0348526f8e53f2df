#include <string>

#include "gles/gles_renderer.h"
#include "null/null_renderer.h"
#include "renderer_table.h"
#include "software/software_renderer.h"
#include "volumepro/volumepro_renderer.h"

namespace stfx {

const std::vector<RendererEntry>& renderer_table() {
  static const std::vector<RendererEntry> table = {
      {"gles", "EGL + OpenGL ES 3 on the GPU (headless or on a window)", [] { return open_gles_renderer(); }, nullptr,
       nullptr},
      {"software", "the CPU resampler, every core (always available)",
       []() -> Result<std::unique_ptr<Renderer>> { return make_software_renderer(); }, nullptr, nullptr},
      {"volumepro",
       "VolumePro-style board model: shear-warp in software (explicit choice only, never chosen by auto, as software "
       "always opens first)",
       []() -> Result<std::unique_ptr<Renderer>> { return make_volumepro_renderer(); },
       [](const std::string& options) { return open_volumepro_renderer(options); },
       "board: capacity 512^3 = 134217728 voxels of any shape, up to 16384 a side (options:\n"
       "volumepro?capacity=WxHxD&downsample=1&threads=N&lut=8|12; larger volumes are refused unless\n"
       "downsample=1); classification by 8- or 12-bit lookup tables, gradients\n"
       "by central differences, Phong shading from a reflectance table, gradient-magnitude opacity; composite, MIP,\n"
       "MinIP (iso: an opaque table, shaded); parallel projection (perspective as an extension); one cut plane\n"
       "with thickness and falloff, one crop box; run-length encoded slices for all three principal axes, front to\n"
       "back with early ray termination, one slice re-encoded per new frame, rows over threads; planes resampled\n"
       "from the board's voxels exactly as software; no time maps"},
      {"null", "draws nothing (tests of the plumbing; never chosen by auto)",
       []() -> Result<std::unique_ptr<Renderer>> { return make_null_renderer(); }, nullptr, nullptr},
  };
  return table;
}

Result<RendererChoice> open_renderer(const std::string& spec, const RendererCheck& refuses) {
  RendererChoice choice;
  const std::size_t query = spec.find('?');
  const std::string name = spec.substr(0, query);
  const std::string options = query == std::string::npos ? std::string() : spec.substr(query + 1);
  if (name != "auto") {
    for (const RendererEntry& entry : renderer_table()) {
      if (name != entry.name) continue;
      if (query != std::string::npos && !entry.open_with) {
        return bad_input(std::string("renderer ") + entry.name + " takes no options (got \"" + spec + "\")");
      }
      auto renderer = query != std::string::npos ? entry.open_with(options) : entry.open();
      if (!renderer)
        return bad_input(std::string("renderer ") + entry.name + " is not available: " + renderer.error().message);
      if (refuses) {
        const std::string why = refuses(**renderer);
        if (!why.empty()) return bad_input(std::string("--renderer ") + entry.name + " " + why);
      }
      choice.renderer = std::move(renderer.value());
      return choice;
    }
    std::string known;
    for (const RendererEntry& entry : renderer_table()) known += std::string(known.empty() ? "" : ", ") + entry.name;
    return bad_input("unknown renderer \"" + name + "\" (expected auto, " + known + ")");
  }
  if (query != std::string::npos) return bad_input("renderer auto takes no options (got \"" + spec + "\")");
  for (const RendererEntry& entry : renderer_table()) {
    if (std::string(entry.name) == "null") continue;
    auto renderer = entry.open();
    if (renderer) {
      const std::string why = refuses ? refuses(**renderer) : std::string();
      if (why.empty()) {
        choice.renderer = std::move(renderer.value());
        return choice;
      }
      choice.passed_over.push_back(std::string(entry.name) + ": " + why);
      continue;
    }
    choice.passed_over.push_back(std::string(entry.name) + ": " + renderer.error().message);
  }
  std::string reasons;
  for (const std::string& r : choice.passed_over) reasons += (reasons.empty() ? "" : "; ") + r;
  return bad_input("no renderer is available (" + reasons + ")");
}

}  // namespace stfx
