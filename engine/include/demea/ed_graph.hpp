#pragma once
// The embedded deformation graph (supplement S.8).
#include <vector>

#include "demea/mesh.hpp"

namespace demea {

struct EDGraph {
  // node_vertex[l] = mesh vertex index of node l, sorted increasingly (so node l is vertex l of
  // the hierarchy level that holds the graph).
  Eigen::VectorXi node_vertex;
  // Canonical node positions g_l (= template positions of node_vertex).
  Vertices positions;
  // Undirected graph edges (l < m) between node indices, from the decimated mesh's connectivity.
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> edges;

  int num_nodes() const { return static_cast<int>(node_vertex.size()); }
};

// Full-edge-collapse quadric decimation with optimal vertex placement (positions move, as in
// MeshLab's filter) and a penalty on face flips and slivers, down to `target_vertices`.
// Deterministic. Returns the decimated mesh (vertices renumbered).
TriMesh decimate_quadric(const TriMesh& mesh, int target_vertices);

// Decimates the mesh to `node_count` vertices, then assigns each decimated vertex, in order, to
// its closest mesh vertex not yet taken (greedy unique assignment), and carries the decimated
// mesh's edges over to the nodes. Throws demea::Error if node_count is < 4 or > mesh vertices.
EDGraph build_ed_graph(const TriMesh& mesh, int node_count);

}  // namespace demea
