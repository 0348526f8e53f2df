#include "geometry/mesh_file.h"

#include <cmath>
#include <filesystem>
#include <system_error>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

namespace stfx {

Result<MeshSurface> read_mesh_file(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return bad_input(path + ": cannot read the mesh: " + ec.message());
  if (size > kMaxMeshFileBytes) {
    return bad_input(path + ": the mesh file is " + std::to_string(size >> 20) + " MiB (at most " +
                     std::to_string(kMaxMeshFileBytes >> 20) + " MiB)");
  }
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr) return bad_input(path + ": not a mesh assimp reads: " + importer.GetErrorString());
  MeshSurface mesh;
  mesh.path = path;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* part = scene->mMeshes[m];
    if ((part->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0) continue;  // points and lines
    if (!part->HasTextureCoords(0)) {
      return bad_input(path + ": mesh " + std::to_string(m) +
                       " has no texture coordinates (a mesh surface needs a (u, v) per vertex: vt in OBJ, s t in PLY)");
    }
    const int base = static_cast<int>(mesh.positions.size());
    for (unsigned k = 0; k < part->mNumVertices; ++k) {
      const aiVector3D p = part->mVertices[k];
      const aiVector3D uv = part->mTextureCoords[0][k];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(uv.x) ||
          !std::isfinite(uv.y)) {
        return bad_input(path + ": vertex " + std::to_string(k) + " of mesh " + std::to_string(m) +
                         " is not a finite number");
      }
      mesh.positions.emplace_back(p.x, p.y, p.z);
      mesh.uvs.emplace_back(uv.x, uv.y);
    }
    for (unsigned f = 0; f < part->mNumFaces; ++f) {
      const aiFace& face = part->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh.triangles.push_back({base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                                base + static_cast<int>(face.mIndices[2])});
    }
  }
  if (mesh.triangles.empty()) return bad_input(path + ": the mesh has no triangles");
  return mesh;
}

}  // namespace stfx
