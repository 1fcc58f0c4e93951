#pragma once
// The triangle mesh every part of the engine exchanges.
#include <Eigen/Core>
#include <string>

namespace demea {

using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  // N x 3 positions
using Faces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;        // F x 3 indices, CCW

struct TriMesh {
  Vertices V;
  Faces F;

  int num_vertices() const { return static_cast<int>(V.rows()); }
  int num_faces() const { return static_cast<int>(F.rows()); }
};

// Throws demea::Error(where, ...) when a face index is out of range, a coordinate is not finite,
// or the mesh has no triangles.
void validate_mesh(const TriMesh& mesh, const std::string& where);

// Largest Euclidean distance between any two vertices (exact; pruned by distance to the centroid).
double max_vertex_distance(const Vertices& V);

// Area-weighted smooth vertex normals of unit length; a vertex in no face (or only in degenerate
// ones) gets (0, 0, 1). Faces must index into V.
Vertices vertex_normals(const Vertices& V, const Faces& F);

// Undirected edges (i < j), sorted lexicographically.
Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> unique_edges(const Faces& F);

}  // namespace demea
