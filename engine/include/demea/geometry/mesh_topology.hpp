#pragma once
// The connectivity the template pipeline works on, derived from an artist's mesh without changing
// its vertices: seam duplicates point at one representative, faces that would break the topology
// are left out, and every vertex carries the connected part it belongs to. The mesh itself keeps
// the vertex count and order of the file it came from, so whatever is exported from a model comes
// back in that order (Blender shape keys and point caches depend on it).
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea {

// Connected parts of the surface: vertices that share a face, transitively. part_of[v] is -1 for a
// vertex in no face. Parts are numbered in the order of their lowest vertex index.
struct MeshParts {
  Eigen::VectorXi part_of;
  int count = 0;
  std::vector<int> vertices;  // per part: how many vertices it holds
};
MeshParts connected_parts(const Faces& F, int num_vertices);

struct MeshTopology {
  // representative[v] = v, or the lower-numbered vertex at the same position (within the weld
  // tolerance) that stands for v. A representative always represents itself.
  Eigen::VectorXi representative;
  // The input faces over representatives only, without faces that repeat a vertex (after
  // welding) and without repeated faces (same three vertices). Orientation is kept.
  Faces faces;
  // Parts of `faces`; a duplicate gets its representative's part, an unreferenced vertex -1.
  MeshParts parts;

  int welded_vertices = 0;        // vertices that are duplicates of a representative
  int unreferenced_vertices = 0;  // representatives in no face
  int removed_faces = 0;          // input faces not in `faces`
  int boundary_edges = 0;         // edges of `faces` with one face
  int nonmanifold_edges = 0;      // edges of `faces` with three or more faces

  // Representatives in at least one face: the vertices the hierarchy and the graph work with.
  int surface_vertices() const;
  bool is_duplicate(int v) const { return representative[v] != v; }
  // parts, surface_vertices, boundary_edges, nonmanifold_edges, welded_vertices,
  // unreferenced_vertices, removed_faces
  nlohmann::json report() const;
};

// Positions closer than weld_tolerance times the bounding-box diagonal are one vertex. The default
// is load_mesh's weld tolerance, so a mesh loaded without welding gets the same seams closed.
MeshTopology mesh_topology(const TriMesh& mesh, double weld_tolerance = 1e-7);

// Triangle areas summed per part (parts as in `parts`).
std::vector<double> part_areas(const Vertices& V, const Faces& F, const MeshParts& parts);

}  // namespace demea
