// Every format other than OBJ/PLY/OFF: read with Assimp, node transforms applied, meshes merged
// in depth-first node order (children in file order), triangles only.
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <string>
#include <vector>

#include "demea/core/error.hpp"
#include "assimp_reader.hpp"

namespace demea::detail {
namespace {

struct Collected {
  std::vector<double> coordinates;
  std::vector<Eigen::RowVector3i> triangles;
};

void collect_node(const std::string& path, const aiScene& scene, const aiNode& node,
                  const aiMatrix4x4& parent_transform, Collected* out) {
  const aiMatrix4x4 transform = parent_transform * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    if (node.mMeshes[m] >= scene.mNumMeshes) throw Error(path, "scene refers to a missing mesh");
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    const int offset = static_cast<int>(out->coordinates.size() / 3);
    for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
      const aiVector3D p = transform * mesh.mVertices[i];
      out->coordinates.insert(out->coordinates.end(), {double(p.x), double(p.y), double(p.z)});
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      for (unsigned k = 0; k < 3; ++k) {
        if (face.mIndices[k] >= mesh.mNumVertices)
          throw Error(path, "face index " + std::to_string(face.mIndices[k]) + " is out of range (" +
                                std::to_string(mesh.mNumVertices) + " vertices)");
      }
      out->triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]),
                                  offset + static_cast<int>(face.mIndices[1]),
                                  offset + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c)
    collect_node(path, scene, *node.mChildren[c], transform, out);
}

}  // namespace

TriMesh read_with_assimp(const std::string& path) {
  Assimp::Importer importer;
  const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType;
  const aiScene* scene = importer.ReadFile(path, flags);
  if (scene == nullptr) throw Error(path, std::string("cannot read mesh: ") + importer.GetErrorString());
  if (scene->mRootNode == nullptr) throw Error(path, "file holds no scene");
  Collected collected;
  collect_node(path, *scene, *scene->mRootNode, aiMatrix4x4(), &collected);
  TriMesh mesh;
  mesh.V = Eigen::Map<const Vertices>(collected.coordinates.data(),
                                      static_cast<Eigen::Index>(collected.coordinates.size() / 3), 3);
  mesh.F.resize(static_cast<Eigen::Index>(collected.triangles.size()), 3);
  for (size_t f = 0; f < collected.triangles.size(); ++f)
    mesh.F.row(static_cast<Eigen::Index>(f)) = collected.triangles[f];
  return mesh;
}

}  // namespace demea::detail
