// The glTF entry points of demea/io/gltf.hpp, as calls of the registered .glb writers
// (plugins/gltf/gltf_writer.cpp holds the serialisation).
#include "demea/io/gltf.hpp"

#include <cmath>

#include "demea/core/error.hpp"
#include "demea/io/export.hpp"
#include "mesh_io_formats.hpp"

namespace demea {
namespace {

ExportOptions export_options(const std::string& path, const GltfOptions& options) {
  if (!(options.scale > 0) || !std::isfinite(options.scale)) throw Error(path, "glTF scale must be positive");
  ExportOptions out;
  out.up = UpAxis::Y;
  out.scale = options.scale;
  out.frames_per_second = options.frames_per_second;
  out.name = options.name;
  return out;
}

std::string glb_path(const std::string& path) {
  if (detail::lowercase_extension(path) != ".glb") throw Error(path, "a binary glTF file must end in .glb");
  return path;
}

}  // namespace

double units_to_metres(const std::string& units) {
  if (units == "m") return 1.0;
  if (units == "cm") return 0.01;
  if (units == "mm") return 0.001;
  throw Error("unknown units '" + units + "' (expected m, cm or mm)");
}

void save_mesh_in_units(const std::string& path, const TriMesh& mesh, const std::string& units) {
  export_mesh(path, mesh, units);
}

void save_glb(const std::string& path, const TriMesh& mesh, const GltfOptions& options) {
  export_mesh(glb_path(path), mesh, "m", export_options(path, options));
}

void save_glb_animation(const std::string& path, const std::vector<Vertices>& frames, const Faces& F,
                        const GltfOptions& options) {
  if (frames.empty()) throw Error(path, "an animation needs at least one frame");
  export_animation(glb_path(path), frames, F, "m", export_options(path, options));
}

}  // namespace demea
