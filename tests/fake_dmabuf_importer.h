// A stand-in for the driver's DMABUF import, for machines whose EGL cannot
// import (Mesa's llvmpipe here: no EGL_EXT_image_dma_buf_import, and the fake
// camera's buffers are memfds, not DMABUFs). It reads the buffer through the
// frame's descriptors (fd, offset, pitch, fourcc), as a driver would, and
// converts it where a driver's sampler would (YUV and BGR with libswscale, the
// copy path's converter, so both paths are comparable byte for byte; R8 stays
// one channel, as a driver samples it). The result reaches the renderer the
// real way: an EGLImage (EGL_KHR_gl_texture_2D_image) bound to a
// GL_TEXTURE_EXTERNAL_OES texture, sampled by shaders/import.frag. Imports
// are cached per buffer_id as the EGL importer does; each call re-reads the
// buffer, since a camera rewrites it.
#pragma once

#define EGL_NO_X11 1
#define MESA_EGL_NO_X11_HEADERS 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>
// After gl3.h: the OES_EGL_image entry point and GL_TEXTURE_EXTERNAL_OES.
#include <GLES2/gl2ext.h>
#include <sys/mman.h>
#include <sys/stat.h>

#include <array>
#include <memory>
#include <optional>
#include <string>

#include "gles/dmabuf_importer.h"
#include "stv/frame.h"
#include "v4l2/pixel_converter.h"

namespace stfx::test {

class FakeDmabufImporter final : public gles::DmabufImporter {
 public:
  struct Counts {
    int imports = 0;  // buffers imported (cache misses)
    int calls = 0;
  };

  // `counts` (optional) outlives the importer, so a test can read it after
  // the renderer took ownership.
  explicit FakeDmabufImporter(Counts* counts = nullptr) : counts_(counts != nullptr ? counts : &own_counts_) {
    create_ = reinterpret_cast<PFNEGLCREATEIMAGEKHRPROC>(eglGetProcAddress("eglCreateImageKHR"));
    destroy_ = reinterpret_cast<PFNEGLDESTROYIMAGEKHRPROC>(eglGetProcAddress("eglDestroyImageKHR"));
    target_ = reinterpret_cast<PFNGLEGLIMAGETARGETTEXTURE2DOESPROC>(eglGetProcAddress("glEGLImageTargetTexture2DOES"));
  }
  FakeDmabufImporter(const FakeDmabufImporter&) = delete;
  FakeDmabufImporter& operator=(const FakeDmabufImporter&) = delete;
  ~FakeDmabufImporter() override {
    for (Entry& entry : cache_) release(entry);
  }

  static gles::DmabufImporterFactory factory(Counts* counts = nullptr) {
    return [counts]() -> Result<std::unique_ptr<gles::DmabufImporter>> {
      auto importer = std::make_unique<FakeDmabufImporter>(counts);
      if (!importer->usable()) return internal_error("fake importer: no EGL_KHR_gl_texture_2D_image here");
      return std::unique_ptr<gles::DmabufImporter>(std::move(importer));
    };
  }

  [[nodiscard]] bool usable() const { return create_ != nullptr && destroy_ != nullptr && target_ != nullptr; }
  [[nodiscard]] const char* name() const override { return "the test's DMABUF stand-in"; }

  Result<unsigned> texture_for(const DmabufFrame& frame) override {
    ++counts_->calls;
    Entry* entry = nullptr;
    for (Entry& e : cache_) {
      if (e.external != 0 && e.buffer_id == frame.buffer_id) entry = &e;
    }
    if (entry == nullptr) {
      entry = &cache_[next_slot_++ % cache_.size()];
      release(*entry);
      auto made = make_entry(frame, *entry);
      if (!made) return made.error();
      ++counts_->imports;
    }
    // Read the buffer now, through its descriptors: what the camera wrote last.
    struct stat about {};
    if (fstat(frame.planes[0].fd, &about) != 0) return bad_input("fake importer: plane 0's fd is not open");
    const auto size = static_cast<std::size_t>(about.st_size);
    void* mapped = mmap(nullptr, size, PROT_READ, MAP_SHARED, frame.planes[0].fd, 0);
    if (mapped == MAP_FAILED) return bad_input("fake importer: plane 0's fd cannot be mapped");
    const auto* base = static_cast<const std::uint8_t*>(mapped) + frame.planes[0].offset;
    const std::size_t bytes = size - frame.planes[0].offset;
    glBindTexture(GL_TEXTURE_2D, entry->source);
    if (frame.drm_fourcc == kDrmR8) {
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(frame.planes[0].pitch));
      glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, frame.width, frame.height, GL_RED, GL_UNSIGNED_BYTE, base);
      glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    } else {
      std::string why;
      const bool converted = entry->converter->convert(base, bytes, rgb_, why);
      if (!converted) {
        munmap(mapped, size);
        return bad_input("fake importer: " + why);
      }
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, frame.width, frame.height, GL_RGB, GL_UNSIGNED_BYTE,
                      rgb_.planes[0].pixels.data());
    }
    munmap(mapped, size);
    if (glGetError() != GL_NO_ERROR) return internal_error("fake importer: upload failed");
    return entry->external;
  }

 private:
  struct Entry {
    std::uint64_t buffer_id = 0;
    GLuint source = 0;  // the 2D texture the "driver" fills
    EGLImageKHR image = EGL_NO_IMAGE_KHR;
    GLuint external = 0;  // its sibling, GL_TEXTURE_EXTERNAL_OES
    std::optional<capture::PixelConverter> converter;
  };

  static std::optional<capture::PixelCode> code_of(std::uint32_t fourcc) {
    if (fourcc == kDrmYuyv) return capture::PixelCode::Yuyv;
    if (fourcc == kDrmNv12) return capture::PixelCode::Nv12;
    if (fourcc == kDrmBgr888) return capture::PixelCode::Rgb24;
    if (fourcc == kDrmRgb888) return capture::PixelCode::Bgr24;
    if (fourcc == kDrmR8) return capture::PixelCode::Grey;
    return std::nullopt;
  }

  Result<void> make_entry(const DmabufFrame& frame, Entry& entry) {
    const auto code = code_of(frame.drm_fourcc);
    if (!code) return bad_input("fake importer: DRM format " + std::to_string(frame.drm_fourcc) + " unknown");
    int bytes_per_pixel = 3;  // RGB24, BGR24
    if (*code == capture::PixelCode::Yuyv) bytes_per_pixel = 2;
    if (*code == capture::PixelCode::Nv12 || *code == capture::PixelCode::Grey) bytes_per_pixel = 1;
    const int expected_planes = *code == capture::PixelCode::Nv12 ? 2 : 1;
    if (frame.plane_count != expected_planes) return bad_input("fake importer: wrong plane count");
    if (frame.planes[0].pitch < static_cast<std::uint32_t>(frame.width * bytes_per_pixel)) {
      return bad_input("fake importer: pitch shorter than a row");
    }
    if (expected_planes == 2 &&
        (frame.planes[1].fd < 0 || frame.planes[1].pitch != frame.planes[0].pitch ||
         frame.planes[1].offset !=
             frame.planes[0].offset + frame.planes[0].pitch * static_cast<std::uint32_t>(frame.height))) {
      return bad_input("fake importer: NV12's chroma plane is not where its descriptors say");
    }
    if (*code != capture::PixelCode::Grey) {
      auto converter = capture::PixelConverter::create({*code, frame.width, frame.height, frame.planes[0].pitch},
                                                       frame.width, frame.height, "fake importer");
      if (!converter) return converter.error();
      entry.converter.emplace(std::move(converter.value()));
    }
    glGenTextures(1, &entry.source);
    glBindTexture(GL_TEXTURE_2D, entry.source);
    glTexStorage2D(GL_TEXTURE_2D, 1, *code == capture::PixelCode::Grey ? GL_R8 : GL_RGB8, frame.width, frame.height);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    const EGLint attributes[] = {EGL_GL_TEXTURE_LEVEL_KHR, 0, EGL_NONE};
    entry.image = create_(eglGetCurrentDisplay(), eglGetCurrentContext(), EGL_GL_TEXTURE_2D_KHR,
                          reinterpret_cast<EGLClientBuffer>(static_cast<std::uintptr_t>(entry.source)), attributes);
    if (entry.image == EGL_NO_IMAGE_KHR) return internal_error("fake importer: eglCreateImageKHR failed");
    glGenTextures(1, &entry.external);
    glBindTexture(GL_TEXTURE_EXTERNAL_OES, entry.external);
    target_(GL_TEXTURE_EXTERNAL_OES, entry.image);
    glBindTexture(GL_TEXTURE_EXTERNAL_OES, 0);
    if (glGetError() != GL_NO_ERROR) return internal_error("fake importer: glEGLImageTargetTexture2DOES failed");
    entry.buffer_id = frame.buffer_id;
    rgb_.allocate(FrameFormat{frame.width, frame.height, ColourModel::Rgb});
    return {};
  }

  void release(Entry& entry) {
    if (entry.external != 0) glDeleteTextures(1, &entry.external);
    if (entry.image != EGL_NO_IMAGE_KHR) destroy_(eglGetCurrentDisplay(), entry.image);
    if (entry.source != 0) glDeleteTextures(1, &entry.source);
    entry = Entry{};
  }

  PFNEGLCREATEIMAGEKHRPROC create_ = nullptr;
  PFNEGLDESTROYIMAGEKHRPROC destroy_ = nullptr;
  PFNGLEGLIMAGETARGETTEXTURE2DOESPROC target_ = nullptr;
  std::array<Entry, 8> cache_{};
  std::size_t next_slot_ = 0;
  Frame rgb_;
  Counts own_counts_;
  Counts* counts_;
};

}  // namespace stfx::test
