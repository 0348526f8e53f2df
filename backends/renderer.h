// The renderer interface: where sampling happens. A renderer holds the STV on
// its side (main memory for software, a 3D texture ring for GLES) and is told
// about each new frame, which updates one slice, never the whole volume.
// Semantics are the resampler's (runtime/sampling/resampler.h, docs/formats.md)
// on every backend: a plane in voxel coordinates of the volume in time order
// (t = 0 the oldest frame held, depth - 1 the newest).
//
// Ownership: open_renderer() transfers a unique_ptr; pixels and images passed
// to a call are borrowed for that call.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/result.h"
#include "geometry/plane.h"
#include "sampling/resampler.h"
#include "stv/frame.h"

namespace stfx {

class Renderer {
 public:
  virtual ~Renderer() = default;
  [[nodiscard]] virtual const char* name() const = 0;
  // Makes room for `capacity` frames of `layout` (1, 3 or 4 channels of 8
  // bits). Fails with a clear reason when the device cannot hold them.
  virtual Result<void> allocate(const PlaneLayout& layout, int capacity) = 0;
  // The newest frame (layout.bytes() bytes, rows packed) replaces the oldest
  // once the volume is full: one slice uploaded.
  virtual Result<void> push(const std::uint8_t* pixels) = 0;
  // Frames held (grows to capacity, then stays).
  [[nodiscard]] virtual int depth() const = 0;
  // Samples the volume on `plane` into `out` (allocated by the caller, its
  // channels those of the volume).
  virtual Result<void> resample(const Plane& plane, const SampleSettings& settings, Image& out) = 0;
};

struct RendererEntry {
  const char* name;         // "software", "gles", "null"
  const char* description;  // one line for `stfx backends`
  // Opens it, or fails with the reason it is not available here.
  std::function<Result<std::unique_ptr<Renderer>>()> open;
};

// The explicit, ordered table: `auto` tries these in order.
const std::vector<RendererEntry>& renderer_table();

struct RendererChoice {
  std::unique_ptr<Renderer> renderer;
  // For `auto`: why each earlier entry was passed over ("gles: no EGL
  // display"), logged once a renderer was chosen; empty otherwise.
  std::vector<std::string> passed_over;
};

// `name` is a table entry or "auto" (the first that opens; quiet until all
// fail, then one error listing every reason).
Result<RendererChoice> open_renderer(const std::string& name);

}  // namespace stfx
