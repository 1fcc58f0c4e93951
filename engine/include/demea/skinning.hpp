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

// Number of neighbours the paper uses: 6 for a graph on hierarchy level 1, 12 on level 2.
int skinning_neighbours_for_level(int graph_level);

// For each vertex its k nearest graph nodes (ties on the smaller node index), ordered by
// distance, with w = exp(-|g - p|^2 / (2 sigma^2)), sigma = (2/3) d_max / sqrt(L).
// The weights ARE normalised to sum 1 per vertex: without it a rigid motion of every node would
// not move the mesh rigidly (sum w != 1 scales the result towards the origin), and the EDL must
// reproduce the template exactly for identity parameters.
Skinning compute_skinning(const Vertices& V, const Vertices& node_positions, int k);

}  // namespace demea
