// DMABUF import for the GLES renderer: a camera's buffer (stv/dmabuf_frame.h)
// becomes a GL_TEXTURE_EXTERNAL_OES texture that shaders/import.frag samples
// into the ring, with no CPU copy.
//
// The importer is an interface so that the renderer's import pass (the
// shader, the ring layer, the order) is tested on machines whose EGL cannot
// import: a test importer stands in for the driver there
// (tests/fake_dmabuf_importer.h). The real one is EGL_EXT_image_dma_buf_import.
//
// Ownership: the renderer owns its importer (unique_ptr); the textures it
// returns stay the importer's. All calls need the renderer's context current.
#pragma once

#include <functional>
#include <memory>

#include "core/result.h"
#include "stv/dmabuf_frame.h"

namespace stfx::gles {

class DmabufImporter {
 public:
  virtual ~DmabufImporter() = default;
  // "EGL_EXT_image_dma_buf_import", for logs.
  [[nodiscard]] virtual const char* name() const = 0;
  // The external texture that samples `frame` (RGB, converted by the driver
  // where the frame is YUV). A buffer seen before is not imported again: its
  // import is cached under frame.buffer_id, and sampling it reads what the
  // camera wrote last. Valid until the next call.
  virtual Result<unsigned> texture_for(const DmabufFrame& frame) = 0;
};

using DmabufImporterFactory = std::function<Result<std::unique_ptr<DmabufImporter>>()>;

// EGL_EXT_image_dma_buf_import on the current context's display, with
// GL_OES_EGL_image_external_essl3 to sample it; fails with the missing
// extension named.
Result<std::unique_ptr<DmabufImporter>> open_egl_dmabuf_importer();

}  // namespace stfx::gles
