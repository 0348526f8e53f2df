// Mesh surfaces from files (Open Asset Import Library, Debian's libassimp):
// OBJ, PLY (ASCII and binary) and the other formats assimp reads. Each
// vertex needs texture coordinates, which are its (u, v) (u across x, v down
// y: as stored, not flipped); its position (x, y, z) is the point (x, y, t).
// Faces are triangulated; every mesh of the file is used.
#pragma once

#include <string>

#include "core/result.h"
#include "geometry/surface.h"

namespace stfx {

inline constexpr std::uint64_t kMaxMeshFileBytes = std::uint64_t{256} << 20;

// Errors are BadInput, "PATH: problem".
Result<MeshSurface> read_mesh_file(const std::string& path);

}  // namespace stfx
