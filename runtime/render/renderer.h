// The renderer interface (GL-free: the backends implement it, backends/ holds
// the table that opens them): where sampling happens. A renderer holds the STV on
// its side (main memory for software, a 3D texture ring for GLES) and is told
// about each new frame, which updates one slice, never the whole volume.
// Semantics are the resampler's (runtime/sampling/resampler.h, docs/formats.md)
// on every backend: a plane in voxel coordinates of the ring in time order,
// t = 0 .. capacity - 1 (capacity - 1 the newest frame); while the ring
// fills, t below capacity - depth reads the oldest frame held (the rolling
// buffer's age clamping, live/live_volume.h), never uninitialised memory.
// An offline clip fills its ring exactly (capacity = its frames).
//
// Ownership: open_renderer() transfers a unique_ptr; pixels and images passed
// to a call are borrowed for that call.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/result.h"
#include "geometry/plane.h"
#include "geometry/surface_grid.h"
#include "sampling/resampler.h"
#include "stv/dmabuf_frame.h"
#include "stv/frame.h"
#include "stv/volume.h"
#include "view/view.h"

namespace stfx {

struct DelayRequest {
  const float* map = nullptr;  // width x height of the output, row-major
  float scale = 1.0f;
  float offset = 0.0f;
  int shutter = 1;
  int threads = 1;
};

class Renderer {
 public:
  virtual ~Renderer() = default;
  [[nodiscard]] virtual const char* name() const = 0;
  // Makes room for `capacity` frames of `layout` (1, 3 or 4 channels of 8
  // bits). Fails with a clear reason when the device cannot hold them.
  virtual Result<void> allocate(const PlaneLayout& layout, int capacity) = 0;
  // How a whole clip sampled with `interpolation` on `planes` (all the
  // render's; empty: not known) is best loaded for adopt() (stv/volume.h):
  // Rows (the default, what push() takes) or the strips the CPU resampler
  // reads fastest.
  [[nodiscard]] virtual VoxelOrder preferred_order(Interpolation interpolation, int channels,
                                                   std::span<const Plane> planes) const;
  // A whole loaded volume (an offline clip, time order, any voxel order)
  // becomes this renderer's: allocate(its layout, its frames) and one push()
  // per frame by default (the volume is freed when the call returns); the
  // software renderer keeps the memory itself, no copy.
  virtual Result<void> adopt(Volume&& volume);
  // The newest frame (layout.bytes() bytes, rows packed) replaces the oldest
  // once the volume is full: one slice uploaded.
  virtual Result<void> push(const std::uint8_t* pixels) = 0;
  // Zero-copy input: whether push_dmabuf() can take a camera's buffers;
  // `why` says how it does, or why it cannot (the default: this renderer
  // reads frames from memory).
  virtual bool accepts_dmabuf(std::string& why);
  // The same as push() of the frame's RGB pixels, read straight from the
  // camera's buffer (stv/dmabuf_frame.h) with no CPU copy. An error leaves
  // the volume as it was: the caller then push()es the copied frame, so
  // nothing is lost.
  virtual Result<void> push_dmabuf(const DmabufFrame& frame);
  // Frames held (grows to capacity, then stays).
  [[nodiscard]] virtual int depth() const = 0;
  // Frames the ring can hold (allocate()'s capacity; 0 before it).
  [[nodiscard]] virtual int capacity() const = 0;
  // The newest frame, unchanged, into `out` (allocated by the caller, the
  // volume's layout). The default samples it on the plane t = capacity() - 1
  // with nearest interpolation (exact on every renderer); a renderer that
  // holds it in memory copies it.
  virtual Result<void> copy_newest(Image& out);
  // Samples the volume on `plane` into `out` (allocated by the caller, its
  // channels those of the volume).
  virtual Result<void> resample(const Plane& plane, const SampleSettings& settings, Image& out) = 0;
  // Samples the volume at the points of a surface grid (geometry/
  // surface_grid.h; the rules of sampling/surface_resampler.h) into `out`
  // (allocated by the caller: the grid's size, the volume's channels). The
  // default says the renderer cannot.
  virtual Result<void> resample_points(const SurfaceGrid& points, const SampleSettings& settings, Image& out);
  // Every output pixel at its own delay (the time map and Liquid Time): the
  // volume at age delay(p) = map[p] * scale + offset frames (0 = newest),
  // clamped to the frames held, linear between the two nearest frames (1/256
  // frame fixed point), averaged over `shutter` frames. RGB volumes; `map` has
  // the output's width x height. The default says the renderer cannot.
  virtual Result<void> sample_delays(const DelayRequest& request, Image& out);
  // A volume view (view/view.h: the camera contract, modes, thresholds,
  // overlays) of the frames held, in time order (t = 0 the oldest), into
  // `out` (allocated here: the settings' size, RGB). The default says the
  // renderer cannot.
  virtual Result<void> render_view(const ViewSettings& settings, Image& out);
};

}  // namespace stfx
