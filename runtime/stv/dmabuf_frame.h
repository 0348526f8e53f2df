// A camera frame as DMABUF descriptors, the way an EGL importer takes them
// (EGL_EXT_image_dma_buf_import: DRM fourcc, size, and per plane an fd, an
// offset and a pitch). Plain data, no device headers: a capture source
// (capture/live_source.h, DmabufSource) fills it, a renderer
// (render/renderer.h, push_dmabuf) imports it.
//
// Ownership: the fds stay the source's and are valid until its next read; a
// renderer that keeps an import (an EGLImage) holds its own reference to the
// buffer, so a closed fd never pulls memory from under it.
#pragma once

#include <array>
#include <cstdint>

namespace stfx {

struct DmabufPlane {
  int fd = -1;
  std::uint32_t offset = 0;
  std::uint32_t pitch = 0;
};

struct DmabufFrame {
  std::uint32_t drm_fourcc = 0;  // DRM_FORMAT_YUYV, _NV12, _R8, _BGR888 (V4L2 RGB24), _RGB888 (V4L2 BGR24)
  int width = 0;
  int height = 0;
  int plane_count = 0;
  std::array<DmabufPlane, 3> planes{};
  // Names the camera buffer behind the planes, unique for the process's
  // lifetime (fd numbers are reused once a camera is closed and reopened): an
  // importer caches its import of a buffer under this id.
  std::uint64_t buffer_id = 0;
};

// DRM fourcc codes (drm_fourcc.h), spelt out so that no libdrm header is needed.
constexpr std::uint32_t drm_fourcc(char a, char b, char c, char d) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(a)) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b)) << 8) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(c)) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(d)) << 24);
}
inline constexpr std::uint32_t kDrmYuyv = drm_fourcc('Y', 'U', 'Y', 'V');
inline constexpr std::uint32_t kDrmNv12 = drm_fourcc('N', 'V', '1', '2');
inline constexpr std::uint32_t kDrmR8 = drm_fourcc('R', '8', ' ', ' ');
inline constexpr std::uint32_t kDrmBgr888 = drm_fourcc('B', 'G', '2', '4');  // R, G, B bytes in memory
inline constexpr std::uint32_t kDrmRgb888 = drm_fourcc('R', 'G', '2', '4');  // B, G, R bytes in memory

// A process-unique buffer id for DmabufFrame::buffer_id (thread-safe, never 0).
std::uint64_t next_dmabuf_buffer_id();

}  // namespace stfx
