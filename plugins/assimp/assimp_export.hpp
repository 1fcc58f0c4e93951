#pragma once
// Meshes written with Assimp's exporters (Collada, binary STL).
#include <ostream>
#include <string>

#include "demea/plugin/plugin.hpp"

namespace demea::detail {

// Assimp exporter ids: "collada", "stlb". The scene holds one node with one mesh (positions,
// normals, triangles in the mesh's order) and one material; no post-processing runs, so the
// exporter sees the vertices as given. Collada files declare `mesh.up` and `mesh.metres_per_unit`. Throws demea::Error naming `where` with Assimp's message.
void write_with_assimp(std::ostream& out, const ExportMesh& mesh, const char* format_id, const std::string& where);

}  // namespace demea::detail
