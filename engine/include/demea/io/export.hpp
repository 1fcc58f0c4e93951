#pragma once
// Writing meshes and vertex animations in artists' formats, through the registered writers
// (demea/plugin/plugin_registry.hpp): the path's extension picks the writer, the writer's conventions
// give the default up axis and scale, and every file is written to a temporary file and renamed.
#include <string>
#include <vector>

#include "demea/io/export_options.hpp"
#include "demea/geometry/mesh.hpp"
#include "demea/core/progress.hpp"

namespace demea {

// Writes `mesh` (data frame: Y up, `data_units`) to `path` in the asset's vertex order: OBJ, PLY,
// STL, GLB, glTF, FBX, DAE, or any plugin's extension. Throws demea::Error naming the path for an
// unknown extension, an invalid mesh or scale, or an unwritable path.
void export_mesh(const std::string& path, const TriMesh& mesh, const std::string& data_units,
                 const ExportOptions& options = {});

// Writes frames of one topology to `target`: .glb/.gltf (morph targets or baked keyframes), .pc2
// or .mdd with the base mesh beside them (target with .obj), or numbered OBJ frames in the folder
// `target` (no extension). Returns every path written, the main one first. `progress` (may be
// null) sees one step per frame prepared; a cancel stops before anything is written (Cancelled).
// Throws demea::Error naming the target for no frames, mismatched vertex counts, a bad frame
// rate or an unwritable path.
std::vector<std::string> export_animation(const std::string& target, const std::vector<Vertices>& frames,
                                          const Faces& F, const std::string& data_units,
                                          const ExportOptions& options = {}, const Progress* progress = nullptr);

}  // namespace demea
