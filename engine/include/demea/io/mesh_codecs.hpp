#pragma once
// The engine's own mesh codecs (OBJ, PLY, OFF), which format plugins register and the engine uses
// for its datasets' meshes. They are parsed natively so that doubles survive exactly and the
// file's own vertex order is kept.
#include <ostream>
#include <string>
#include <string_view>

#include "demea/geometry/mesh.hpp"

namespace demea::detail {

// Each reader gets the whole file content; `path` is only for error messages. Polygons are split
// into triangle fans; points and lines are skipped. Throws demea::Error(path, ...).
TriMesh read_obj(const std::string& path, std::string_view content);
TriMesh read_off(const std::string& path, std::string_view content);
TriMesh read_ply(const std::string& path, std::string_view content);

void write_ply(std::ostream& out, const TriMesh& mesh);
// Shortest round-trip doubles, 1-based faces, no normals (reads back bit-exactly).
void write_obj(std::ostream& out, const TriMesh& mesh);

// The whole file as text for the readers above: refuses UTF-16 (naming the file) and drops a
// UTF-8 byte-order mark. Throws demea::Error(path, ...) when it cannot be read.
std::string read_mesh_text(const std::string& path);

// The file name's extension in lower case, with its dot (".obj"); empty when there is none.
std::string lowercase_extension(const std::string& path);

}  // namespace demea::detail
