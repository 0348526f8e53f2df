#include "gles/point_grid_texture.h"

#include "gles/gl_util.h"

namespace stfx::gles {

Result<void> PointGridTexture::upload(const SurfaceGrid& grid) {
  if (grid.width != width_ || grid.height != height_) {
    release();
    glGenTextures(1, &texture_);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGB32I, grid.width, grid.height);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    STFX_TRY(gl_check("surface points texture"));
    width_ = grid.width;
    height_ = grid.height;
    interleaved_.resize(3 * grid.x.size());
  }
  for (std::size_t k = 0; k < grid.x.size(); ++k) {
    interleaved_[3 * k] = grid.x[k];
    interleaved_[3 * k + 1] = grid.y[k];
    interleaved_[3 * k + 2] = grid.t[k];
  }
  glBindTexture(GL_TEXTURE_2D, texture_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, width_, height_, GL_RGB_INTEGER, GL_INT, interleaved_.data());
  return gl_check("surface points upload");
}

void PointGridTexture::release() {
  glDeleteTextures(1, &texture_);
  texture_ = 0;
  width_ = 0;
  height_ = 0;
}

}  // namespace stfx::gles
