#pragma once
// Internal readers behind load_mesh. OBJ, PLY and OFF are parsed natively so that doubles survive
// exactly and the file's own vertex order is kept (Assimp stores float and renumbers vertices by
// face corner); every other format goes through Assimp.
#include <string>
#include <string_view>
#include <vector>
#include <ostream>

#include "demea/mesh.hpp"
#include "demea/mesh_io.hpp"

namespace demea::detail {

// Each reader gets the whole file content; `path` is only for error messages. Polygons are split
// into triangle fans; points and lines are skipped. Throws demea::Error(path, ...).
TriMesh read_obj(const std::string& path, std::string_view content);
TriMesh read_off(const std::string& path, std::string_view content);
TriMesh read_ply(const std::string& path, std::string_view content);
TriMesh read_with_assimp(const std::string& path);
// What load_mesh does with a reader's mesh: refuses one without triangles, validates it and welds
// it as `options` say (tests/fuzz runs the readers on bytes and then this).
TriMesh finish_loaded_mesh(TriMesh mesh, const std::string& path, const LoadOptions& options);

void write_ply(std::ostream& out, const TriMesh& mesh);
// Shortest round-trip doubles, 1-based faces, no normals (reads back bit-exactly).
void write_obj(std::ostream& out, const TriMesh& mesh);

// Strict number parsing shared by the text readers: the whole token must be a number.
bool parse_double(std::string_view token, double* value);
bool parse_long(std::string_view token, long long* value);

// The file name's extension in lower case, with its dot (".obj"); empty when there is none.
std::string lowercase_extension(const std::string& path);

// Splits `line` at spaces and tabs.
void split_whitespace(std::string_view line, std::vector<std::string_view>* tokens);

}  // namespace demea::detail
