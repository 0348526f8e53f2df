// The GLES renderer's volume views (runtime/view/view.h): shaders/view.frag
// casts one ray per pixel through the STV ring with the software ray
// caster's semantics (backends/software/ray_march.cpp: sample positions
// anchored on the voxel grid, trilinear with clamping, the alpha table
// corrected for the step, early termination, iso refinement and shading).
// The caller binds the framebuffer, viewport and vertex array, then reads
// back and draws the overlays (draw_view_segments) on the CPU. No
// empty-space skipping on the GPU (it would never change the image).
#pragma once

#include <GLES3/gl3.h>

#include "core/result.h"
#include "view/view.h"

namespace stfx::gles {

// The ring of frames as the view shader reads it (see gles_renderer.cpp).
struct RingTexture {
  GLuint texture = 0;  // GL_TEXTURE_2D_ARRAY, unsigned-integer texels
  int width = 0;
  int height = 0;
  int channels = 1;
  int depth = 0;     // frames held, >= 1
  int capacity = 0;  // layers
  int head = 0;      // layer the next push writes
};

class ViewProgram {
 public:
  ViewProgram() = default;
  ViewProgram(const ViewProgram&) = delete;
  ViewProgram& operator=(const ViewProgram&) = delete;

  // Links the program and makes the transfer-function table (current context).
  Result<void> init();
  // Frees the GL objects (current context); the destructor does not (the
  // context may be gone by then).
  void release();

  // One draw of the view into the bound framebuffer, whose viewport is
  // geometry.width x geometry.height.
  Result<void> draw(const ViewSettings& settings, const RingTexture& ring, const ViewGeometry& geometry);

 private:
  static constexpr GLint kTableUnit = 3;  // 0: volume, 1: row plans, 2: delay map

  GLuint program_ = 0;
  GLuint table_ = 0;
  GLint loc_size_ = -1, loc_capacity_ = -1, loc_head_ = -1, loc_rgb_ = -1, loc_color_ = -1, loc_mode_ = -1,
        loc_view_ = -1, loc_centre_ = -1, loc_right_ = -1, loc_down_ = -1, loc_forward_ = -1, loc_spacing_ = -1,
        loc_perspective_ = -1, loc_eye_ = -1, loc_step_ = -1, loc_low_ = -1, loc_high_ = -1, loc_iso_hit_ = -1,
        loc_iso_ = -1, loc_background_ = -1;
};

}  // namespace stfx::gles
