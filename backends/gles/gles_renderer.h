// The GLES renderer: EGL (surfaceless or pbuffer when headless) + OpenGL ES 3.
// The STV lives in a 2D array texture used as a ring: a new frame is one
// glTexSubImage3D of one layer. Resampling runs in a fragment shader
// (shaders/resample.frag) into a framebuffer, read back for file output;
// time maps in shaders/delay.frag, volume views in shaders/view.frag.
#pragma once

#include <memory>

#include "core/result.h"
#include "gles/dmabuf_importer.h"
#include "render/renderer.h"

namespace stfx {

// Fails with the reason (no EGL display, no GLES 3 context, ...) when this
// machine cannot run it. `importer` makes the DMABUF importer push_dmabuf()
// uses (empty: EGL_EXT_image_dma_buf_import); tests pass a stand-in.
Result<std::unique_ptr<Renderer>> open_gles_renderer(gles::DmabufImporterFactory importer = {});

}  // namespace stfx
