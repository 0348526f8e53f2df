// The GLES renderer's DMABUF path: an imported camera frame (an external
// texture from a DmabufImporter) drawn into one layer of the ring with
// shaders/import.frag, instead of the CPU copy and glTexSubImage3D of push().
//
// Ownership: the pass owns its program, framebuffer and vertex array; the
// ring texture and the external texture are borrowed for the call. Needs the
// renderer's context current.
#pragma once

#include <GLES3/gl3.h>

#include <cstdint>

#include "core/result.h"

namespace stfx::gles {

class ImportPass {
 public:
  ImportPass() = default;
  ImportPass(const ImportPass&) = delete;
  ImportPass& operator=(const ImportPass&) = delete;
  ~ImportPass();  // with the context current

  // Links the program; fails where the context cannot sample external images.
  Result<void> init();

  // Samples `external` (a GL_TEXTURE_EXTERNAL_OES texture of width x height;
  // `grey`: an R8 image, its red channel the grey level) into layer `layer`
  // of `ring` (a 2D array texture of RGBA8UI of the same size).
  Result<void> draw(GLuint external, bool grey, int width, int height, GLuint ring, int layer);

 private:
  GLuint program_ = 0;
  GLuint framebuffer_ = 0;
  GLuint vertex_array_ = 0;
  GLint loc_size_ = -1;
  GLint loc_grey_ = -1;
};

}  // namespace stfx::gles
