// A surface grid's points (runtime/geometry/surface_grid.h) as an RGB32I
// texture the resample shader reads (u_point_grid): (x, y, t) in 16.16 fixed
// point per output pixel. Allocated once per size; each upload interleaves
// the grid into a buffer kept for the next. Needs the renderer's current
// context; release() before the context goes.
#pragma once

#include <GLES3/gl3.h>

#include <cstdint>
#include <vector>

#include "core/result.h"
#include "geometry/surface_grid.h"

namespace stfx::gles {

class PointGridTexture {
 public:
  Result<void> upload(const SurfaceGrid& grid);
  [[nodiscard]] GLuint texture() const { return texture_; }
  void release();

 private:
  GLuint texture_ = 0;
  int width_ = 0;
  int height_ = 0;
  std::vector<std::int32_t> interleaved_;
};

}  // namespace stfx::gles
