#pragma once
// One skinning row's weights made a partition of unity (engine/src/geometry/*skinning.cpp).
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

}  // namespace demea::detail
