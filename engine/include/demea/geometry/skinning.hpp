#pragma once
// Skinning of template vertices to ED-graph nodes (supplement S.2).
#include <string>

#include "demea/geometry/mesh.hpp"

namespace demea {

// How a vertex finds its nodes: the paper's Euclidean nearest nodes, or the nodes nearest along
// the surface (edge paths, seams joined), which keeps a finger's vertices off the next finger.
enum class SkinningKind { Euclidean, Surface };
const char* skinning_kind_name(SkinningKind kind);  // "euclidean", "surface"
// Throws demea::Error naming the choices for any other text.
SkinningKind parse_skinning_kind(const std::string& text);

struct Skinning {
  Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> nodes;       // N x k
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> weights;  // N x k
  double sigma = 0.0;
  SkinningKind kind = SkinningKind::Euclidean;
  int k() const { return static_cast<int>(nodes.cols()); }
};

// Number of neighbours the paper uses: 6 for a graph on hierarchy level 1, 12 on level 2 (and
// on the deeper graph levels of large meshes).
int skinning_neighbours_for_level(int graph_level);

// For each vertex its k nearest graph nodes by Euclidean distance (ties on the smaller node index),
// ordered by distance, with w = exp(-|g - p|^2 / (2 sigma^2)), sigma = (2/3) d_max / sqrt(L),
// d_max = max_vertex_distance(V) (mesh vertices, not nodes), L = number of nodes. k > L uses
// k = L. A vertex whose k weights all underflow to 0 (far from every node, or sigma = 0 because
// all vertices coincide) gets weight 1 on its nearest node and 0 on the others.
// Throws demea::Error for no nodes, no vertices, k < 1 or a non-finite coordinate.
// The weights ARE normalised to sum 1 per vertex: without it a rigid motion of every node would
// not move the mesh rigidly (sum w != 1 scales the result towards the origin), and the EDL must
// reproduce the template exactly for identity parameters.
Skinning compute_skinning(const Vertices& V, const Vertices& node_positions, int k);

// Median over the nodes of the straight-line distance to the nearest other node (0 for fewer
// than two nodes): the scale of the surface skinning's search radius, and of the coverage where
// no path along the surface joins two nodes.
double median_node_spacing(const Vertices& nodes);

// The same weights over distances along the surface of `surface` (the level-0 mesh with seams
// joined: its faces index only representatives): per vertex the k nodes nearest along the mesh
// edges, w = exp(-d^2 / (2 sigma^2)) with the Euclidean rule's sigma. Nodes are mesh vertices
// (`node_vertex`). A seam duplicate copies its representative's row (representatives as
// mesh_topology gives them: each represents itself). The search radius along the surface is
// 2.5 max(1, sqrt(k / pi)) median_node_spacing(node_positions); ties go to the smaller node. A
// vertex no node reaches within it (a loose vertex, a part without a node) falls back to the
// Euclidean rule. Fewer than k reachable nodes leave the remaining entries at weight 0 on the
// farthest node reached.
// Throws as compute_skinning does.
Skinning compute_surface_skinning(const TriMesh& surface, const Eigen::VectorXi& representative,
                                  const Vertices& node_positions, const Eigen::VectorXi& node_vertex, int k);

// Share of the surface vertices (in faces of `surface`) that give more than 5% of their weight to
// nodes whose path along the surface is over 2.5 times the straight line (or that no path
// reaches): weight leaking across a gap, such as from one finger to the next.
double skinning_leak_fraction(const TriMesh& surface, const Skinning& skinning, const Vertices& node_positions,
                              const Eigen::VectorXi& node_vertex);

}  // namespace demea
