// The ordered table of renderer backends (one folder each) that `--renderer
// auto` walks, and the function that opens one. The interface itself is
// runtime/render/renderer.h.
//
// Ownership: open_renderer() transfers a unique_ptr.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/result.h"
#include "render/renderer.h"

namespace stfx {

struct RendererEntry {
  const char* name;         // "software", "gles", "volumepro", "null"
  const char* description;  // one line for `stfx backends`
  // Opens it, or fails with the reason it is not available here.
  std::function<Result<std::unique_ptr<Renderer>>()> open;
  // Opens it with options, the part after '?' of the name given to
  // open_renderer ("volumepro?capacity=256x256x256&downsample=1"); null: the
  // entry takes no options.
  std::function<Result<std::unique_ptr<Renderer>>(const std::string& options)> open_with;
  // More lines for `stfx backends` (a device model's capacity and features), or null.
  const char* details;
};

// The explicit, ordered table: `auto` tries these in order.
const std::vector<RendererEntry>& renderer_table();

struct RendererChoice {
  std::unique_ptr<Renderer> renderer;
  // For `auto`: why each earlier entry was passed over ("gles: no EGL
  // display"), logged once a renderer was chosen; empty otherwise.
  std::vector<std::string> passed_over;
};

// `name` is a table entry, optionally with options ("volumepro?capacity=
// 256x256x256", for the entries that take them), or "auto" (the first that
// opens; quiet until all fail, then one error listing every reason).
//
// `refuses` (optional) says why an opened renderer cannot do the caller's job
// (empty: it can), before anything is loaded: `auto` then passes over it to
// the next entry; a named renderer that refuses is a BadInput error.
using RendererCheck = std::function<std::string(const Renderer&)>;
Result<RendererChoice> open_renderer(const std::string& name, const RendererCheck& refuses = {});

}  // namespace stfx
