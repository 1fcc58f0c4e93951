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

// Places `node_count` nodes over the connected parts in proportion to their surface area (every
// part gets at least one, so a mesh of more parts than nodes gets one node per part). Each part is
// decimated to its count, then each decimated vertex, in order, takes its closest vertex of that
// part not yet taken (greedy unique assignment, supplement S.8); a part the decimation cannot bring
// to its count gets farthest-point samples instead. Edges come from the decimated meshes; on a mesh
// of several parts each node is also linked to its 4 nearest nodes (Sumner et al. 2007) and any
// components still apart are joined through their closest node pair, so an eye or a shirt follows
// the body. Vertices in no face never become nodes. Throws demea::Error if node_count is < 4 or
// more than the vertices in faces.
EDGraph build_ed_graph(const TriMesh& mesh, int node_count);

}  // namespace demea
