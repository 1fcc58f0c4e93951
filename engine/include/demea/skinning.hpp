#pragma once
// Skinning of template vertices to ED-graph nodes (supplement S.2).
#include "demea/mesh.hpp"

namespace demea {

struct Skinning {
  Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> nodes;       // N x k
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> weights;  // N x k
  double sigma = 0.0;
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

}  // namespace demea
