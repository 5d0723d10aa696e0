// Mesh files through assimp (kept in its own translation unit).
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "imdial/grasp/synth.h"

namespace imdial::grasp {

Result<Mesh> load_mesh(const std::filesystem::path& path) {
  auto err = [&](std::string msg) {
    return file_error(path.string(), std::move(msg), "mesh");
  };
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return err("cannot open file");
  Assimp::Importer importer;
  const aiScene* s = importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                          aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (!s) {
    std::string m = importer.GetErrorString();
    return err(m.empty() ? "assimp could not read the file" : m);
  }
  if (s->mFlags & AI_SCENE_FLAGS_INCOMPLETE) return err("incomplete scene (assimp flags it AI_SCENE_FLAGS_INCOMPLETE)");
  Mesh out;
  for (unsigned mi = 0; mi < s->mNumMeshes; ++mi) {
    const aiMesh* m = s->mMeshes[mi];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < m->mNumVertices; ++v)
      out.vertices.emplace_back(m->mVertices[v].x, m->mVertices[v].y, m->mVertices[v].z);
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      out.faces.push_back({base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                           base + static_cast<int>(face.mIndices[2])});
    }
  }
  if (out.faces.empty()) return err("no triangles in the file");
  for (const auto& v : out.vertices)
    if (!v.allFinite()) return err("non-finite vertex coordinates");
  return out;
}

}  // namespace imdial::grasp
