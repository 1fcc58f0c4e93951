#pragma once
// Error measures in the data's own units.
#include <vector>

#include "demea/mesh.hpp"

namespace demea {

struct ErrorStats {
  double mean = 0, std = 0, median = 0, max = 0, rms = 0;
  long long count = 0;
};

// Statistics over a list of values (std is the population standard deviation).
ErrorStats summarize(std::vector<double> values);

// |a_i - b_i| per vertex. Throws demea::Error if the shapes differ.
Eigen::VectorXd per_vertex_error(const Vertices& a, const Vertices& b);

// Relative edge-length distortion per edge of F: | |e_pred| - |e_ref| | / |e_ref|.
Eigen::VectorXd edge_length_distortion(const Vertices& predicted, const Vertices& reference,
                                       const Faces& F);

}  // namespace demea
