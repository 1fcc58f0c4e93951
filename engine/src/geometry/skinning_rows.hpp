#pragma once
// Skinning rows, shared by the Euclidean and the surface rule (engine/src/geometry/*skinning.cpp).
#include <utility>
#include <vector>

#include "demea/geometry/skinning.hpp"

namespace demea::detail {

// Divides row v's weights by their sum. When every weight underflowed (a vertex far from all its
// nodes, or a zero-size mesh) the first (nearest) node alone moves the vertex, which keeps the
// blend rigid.
inline void normalise_weights(Skinning& skinning, int v) {
  const double total = skinning.weights.row(v).sum();
  if (total > 0.0) {
    skinning.weights.row(v) /= total;
  } else {
    skinning.weights.row(v).setZero();
    skinning.weights(v, 0) = 1.0;
  }
}

// A skinning of V to the nodes with compute_skinning's shape, k and sigma, its rows not yet
// filled. Throws as compute_skinning does.
Skinning unfilled_skinning(const Vertices& V, const Vertices& node_positions, int k);

// Fills row v by compute_skinning's rule: the k nearest nodes by straight-line distance.
// `candidates` is scratch space, kept between calls to save allocations.
void fill_euclidean_row(Skinning& skinning, const Vertices& V, const Vertices& node_positions, int v,
                        std::vector<std::pair<double, int>>& candidates);

}  // namespace demea::detail
