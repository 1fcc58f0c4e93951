#pragma once
// Every mesh format Assimp imports, read into one triangle mesh.
#include <string>

#include "demea/geometry/mesh.hpp"

namespace demea::detail {

// Node transforms applied, meshes merged in depth-first node order (children in file order),
// triangles only. Throws demea::Error(path, ...) with Assimp's message.
TriMesh read_with_assimp(const std::string& path);

}  // namespace demea::detail
