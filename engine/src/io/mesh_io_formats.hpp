#pragma once
// Internal helpers of the mesh codecs (demea/io/mesh_codecs.hpp) and of load_mesh.
#include <string>
#include <string_view>
#include <vector>
#include <ostream>

#include "demea/geometry/mesh.hpp"
#include "demea/io/mesh_codecs.hpp"
#include "demea/io/mesh_io.hpp"

namespace demea::detail {

// What load_mesh does with a reader's mesh: refuses one without triangles, validates it and welds
// it as `options` say (tests/fuzz runs the readers on bytes and then this).
TriMesh finish_loaded_mesh(TriMesh mesh, const std::string& path, const LoadOptions& options);

// Strict number parsing shared by the text readers: the whole token must be a number.
bool parse_double(std::string_view token, double* value);
bool parse_long(std::string_view token, long long* value);

// Splits `line` at spaces and tabs.
void split_whitespace(std::string_view line, std::vector<std::string_view>* tokens);

}  // namespace demea::detail
