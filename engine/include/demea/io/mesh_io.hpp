#pragma once
// Mesh files in and out.
#include <string>

#include "demea/geometry/mesh.hpp"

namespace demea {

struct LoadOptions {
  // Merge vertices that share a position exactly (after Assimp splits them at UV/normal seams).
  bool weld = true;
  // Positions closer than this (relative to the bounding-box diagonal) are the same vertex.
  double weld_tolerance = 1e-7;
};

// For meshes that must match a template vertex for vertex (samples, ground truth, a mesh exported
// and read back): no welding, so the file's vertices come back as written.
inline LoadOptions template_vertex_order() {
  LoadOptions options;
  options.weld = false;
  return options;
}

// Loads through the registered mesh readers (demea/plugin/plugin_registry.hpp): OBJ, PLY, OFF, STL,
// glTF/GLB, FBX, DAE, X, BLEND (anything Assimp reads) or a plugin's format, triangulated,
// all meshes of the scene merged in node order with node transforms applied. OBJ, PLY and OFF are
// parsed natively: coordinates keep full double precision and the file's own vertex order
// (Assimp reads float and renumbers by face corner); polygons become triangle fans, points and
// lines are skipped. With weld, vertices are merged by position and numbered in order of first
// appearance, so the same file always gives the same order, and faces that collapse are dropped.
// Throws demea::Error(path, ...) for a missing or empty file, an unreadable or unsupported file
// (with Assimp's message), a file with no triangles, NaN or infinite coordinates, or an index out
// of range.
TriMesh load_mesh(const std::string& path, const LoadOptions& options = {});

// What load_mesh(path, options) returns, made from what load_mesh(path, template_vertex_order())
// returned for the same file, so that a command needing both reads the file once. Throws as
// load_mesh does when welding leaves no triangle.
TriMesh weld_as_loaded(TriMesh unwelded, const std::string& path, const LoadOptions& options = {});

// Writes by the extension through the registered mesh writers (export_mesh in metres, Y up, so no
// axis or unit change): OBJ or PLY (binary little-endian, float64 x/y/z, int32 indices), whose
// coordinates load back bit-exactly in the same order (OBJ uses the shortest text that reads back
// to the same double), and GLB, glTF, FBX, DAE, STL or a plugin's format. Written to a temporary
// file in the same folder, then renamed, so an existing file is never left half-written. Throws
// demea::Error for an extension no writer handles or an invalid mesh.
void save_mesh(const std::string& path, const TriMesh& mesh);
void save_obj(const std::string& path, const TriMesh& mesh);
void save_ply(const std::string& path, const TriMesh& mesh);

// Merges vertices whose positions agree within tolerance (absolute), keeping first-appearance
// order; drops faces that become degenerate. Returns the old-to-new vertex map in `remap`.
TriMesh weld_vertices(const TriMesh& mesh, double tolerance, Eigen::VectorXi* remap = nullptr);

}  // namespace demea
