// EGL_EXT_image_dma_buf_import (see dmabuf_importer.h). One EGLImage and one
// external texture per camera buffer, made the first time the buffer is seen
// and kept: a V4L2 queue cycles through a handful of buffers, so after the
// first few frames an import costs a texture bind and nothing is allocated.
// A camera that is closed and reopened exports new buffers under new ids; the
// old imports age out of the cache (least recently used first).
#include "gles/dmabuf_importer.h"

#define EGL_NO_X11 1
#define MESA_EGL_NO_X11_HEADERS 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>
// After gl3.h: the OES_EGL_image entry point and GL_TEXTURE_EXTERNAL_OES.
#include <GLES2/gl2ext.h>

#include <array>
#include <cstdint>
#include <string>

#include "gles/gl_util.h"

namespace stfx::gles {
namespace {

bool is_yuv(std::uint32_t fourcc) {
  return fourcc == kDrmYuyv || fourcc == kDrmNv12;
}

class EglDmabufImporter final : public DmabufImporter {
 public:
  EglDmabufImporter(EGLDisplay display, PFNEGLCREATEIMAGEKHRPROC create, PFNEGLDESTROYIMAGEKHRPROC destroy,
                    PFNGLEGLIMAGETARGETTEXTURE2DOESPROC target)
      : display_(display), create_image_(create), destroy_image_(destroy), target_texture_(target) {}

  EglDmabufImporter(const EglDmabufImporter&) = delete;
  EglDmabufImporter& operator=(const EglDmabufImporter&) = delete;

  ~EglDmabufImporter() override {
    for (Entry& entry : cache_) release(entry);
  }

  [[nodiscard]] const char* name() const override { return "EGL_EXT_image_dma_buf_import"; }

  Result<unsigned> texture_for(const DmabufFrame& frame) override {
    ++clock_;
    Entry* oldest = &cache_[0];
    for (Entry& entry : cache_) {
      if (entry.texture != 0 && entry.buffer_id == frame.buffer_id) {
        entry.last_use = clock_;
        return entry.texture;
      }
      if (entry.last_use < oldest->last_use) oldest = &entry;
    }
    if (frame.plane_count < 1 || frame.plane_count > 3 || frame.width < 1 || frame.height < 1) {
      return bad_input("DMABUF import: a frame of " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                       " with " + std::to_string(frame.plane_count) + " planes");
    }
    release(*oldest);
    // EGL_DMA_BUF_PLANEk_{FD,OFFSET,PITCH}_EXT for k = 0, 1, 2.
    constexpr std::array<std::array<EGLint, 3>, 3> kPlaneKeys{{
        {EGL_DMA_BUF_PLANE0_FD_EXT, EGL_DMA_BUF_PLANE0_OFFSET_EXT, EGL_DMA_BUF_PLANE0_PITCH_EXT},
        {EGL_DMA_BUF_PLANE1_FD_EXT, EGL_DMA_BUF_PLANE1_OFFSET_EXT, EGL_DMA_BUF_PLANE1_PITCH_EXT},
        {EGL_DMA_BUF_PLANE2_FD_EXT, EGL_DMA_BUF_PLANE2_OFFSET_EXT, EGL_DMA_BUF_PLANE2_PITCH_EXT},
    }};
    std::array<EGLint, 32> attributes{};
    std::size_t n = 0;
    auto put = [&](EGLint key, EGLint value) {
      attributes[n++] = key;
      attributes[n++] = value;
    };
    put(EGL_WIDTH, frame.width);
    put(EGL_HEIGHT, frame.height);
    put(EGL_LINUX_DRM_FOURCC_EXT, static_cast<EGLint>(frame.drm_fourcc));
    for (int k = 0; k < frame.plane_count; ++k) {
      const DmabufPlane& plane = frame.planes[static_cast<std::size_t>(k)];
      put(kPlaneKeys[static_cast<std::size_t>(k)][0], plane.fd);
      put(kPlaneKeys[static_cast<std::size_t>(k)][1], static_cast<EGLint>(plane.offset));
      put(kPlaneKeys[static_cast<std::size_t>(k)][2], static_cast<EGLint>(plane.pitch));
    }
    if (is_yuv(frame.drm_fourcc)) {
      // What libswscale assumes on the copy path, so both paths agree.
      put(EGL_YUV_COLOR_SPACE_HINT_EXT, EGL_ITU_REC601_EXT);
      put(EGL_SAMPLE_RANGE_HINT_EXT, EGL_YUV_NARROW_RANGE_EXT);
    }
    attributes[n] = EGL_NONE;
    EGLImageKHR image = create_image_(display_, EGL_NO_CONTEXT, EGL_LINUX_DMA_BUF_EXT, nullptr, attributes.data());
    if (image == EGL_NO_IMAGE_KHR) {
      return internal_error("DMABUF import: eglCreateImageKHR(EGL_LINUX_DMA_BUF_EXT) failed with EGL error " +
                            std::to_string(eglGetError()));
    }
    GLuint texture = 0;
    glGenTextures(1, &texture);
    glBindTexture(GL_TEXTURE_EXTERNAL_OES, texture);
    target_texture_(GL_TEXTURE_EXTERNAL_OES, image);
    if (auto bound = gl_check("glEGLImageTargetTexture2DOES"); !bound) {
      glDeleteTextures(1, &texture);
      destroy_image_(display_, image);
      return bound.error();
    }
    *oldest = Entry{frame.buffer_id, image, texture, clock_};
    return texture;
  }

 private:
  struct Entry {
    std::uint64_t buffer_id = 0;
    EGLImageKHR image = EGL_NO_IMAGE_KHR;
    GLuint texture = 0;
    std::uint64_t last_use = 0;
  };

  void release(Entry& entry) {
    if (entry.texture != 0) glDeleteTextures(1, &entry.texture);
    if (entry.image != EGL_NO_IMAGE_KHR) destroy_image_(display_, entry.image);
    entry = Entry{};
  }

  EGLDisplay display_;
  PFNEGLCREATEIMAGEKHRPROC create_image_;
  PFNEGLDESTROYIMAGEKHRPROC destroy_image_;
  PFNGLEGLIMAGETARGETTEXTURE2DOESPROC target_texture_;
  // A V4L2 queue is 2-8 buffers; eight imports cover it with no churn.
  std::array<Entry, 8> cache_{};
  std::uint64_t clock_ = 0;
};

}  // namespace

Result<std::unique_ptr<DmabufImporter>> open_egl_dmabuf_importer() {
  EGLDisplay display = eglGetCurrentDisplay();
  if (display == EGL_NO_DISPLAY) return internal_error("DMABUF import: no current EGL display");
  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  for (const char* needed : {"EGL_EXT_image_dma_buf_import", "EGL_KHR_image_base"}) {
    if (!has_extension(extensions, needed)) return bad_input(std::string("the EGL display has no ") + needed);
  }
  const auto* gl_extensions = reinterpret_cast<const char*>(glGetString(GL_EXTENSIONS));  // NOLINT: GLubyte*
  if (!has_extension(gl_extensions, "GL_OES_EGL_image_external_essl3")) {
    return bad_input("the GLES context has no GL_OES_EGL_image_external_essl3");
  }
  auto create = reinterpret_cast<PFNEGLCREATEIMAGEKHRPROC>(eglGetProcAddress("eglCreateImageKHR"));
  auto destroy = reinterpret_cast<PFNEGLDESTROYIMAGEKHRPROC>(eglGetProcAddress("eglDestroyImageKHR"));
  auto target =
      reinterpret_cast<PFNGLEGLIMAGETARGETTEXTURE2DOESPROC>(eglGetProcAddress("glEGLImageTargetTexture2DOES"));
  if (create == nullptr || destroy == nullptr || target == nullptr) {
    return internal_error("DMABUF import: the EGL image entry points are missing");
  }
  return std::unique_ptr<DmabufImporter>(std::make_unique<EglDmabufImporter>(display, create, destroy, target));
}

}  // namespace stfx::gles
