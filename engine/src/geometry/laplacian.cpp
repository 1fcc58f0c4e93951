#include "demea/geometry/laplacian.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "demea/core/error.hpp"

namespace demea {
namespace {

// diagonal_shift * I subtracted from L = I - D^{-1/2} A D^{-1/2} (isolated rows of L are zero).
// Explicit zeros are never stored, so the pattern of L - I has no diagonal on connected rows.
SparseMatrix shifted_normalized_laplacian(const Faces& F, int num_vertices, double diagonal_shift,
                                          const std::string& where) {
  if (num_vertices < 0) throw Error(where, "negative vertex count");
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      if (F(f, c) < 0 || F(f, c) >= num_vertices) {
        throw Error(where, "face " + std::to_string(f) + " uses vertex " + std::to_string(F(f, c)) +
                               " but there are only " + std::to_string(num_vertices) + " vertices");
      }
    }
  }
  const auto edges = unique_edges(F);
  std::vector<int> degree(num_vertices, 0);
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    ++degree[edges(e, 0)];
    ++degree[edges(e, 1)];
  }
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(2 * static_cast<size_t>(edges.rows()) + static_cast<size_t>(num_vertices));
  for (int v = 0; v < num_vertices; ++v) {
    const double diagonal = (degree[v] > 0 ? 1.0 : 0.0) - diagonal_shift;
    if (diagonal != 0.0) entries.emplace_back(v, v, diagonal);
  }
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    const int i = edges(e, 0), j = edges(e, 1);
    const double value = -1.0 / std::sqrt(static_cast<double>(degree[i]) * degree[j]);
    entries.emplace_back(i, j, value);
    entries.emplace_back(j, i, value);
  }
  SparseMatrix laplacian(num_vertices, num_vertices);
  laplacian.setFromTriplets(entries.begin(), entries.end());
  laplacian.makeCompressed();
  return laplacian;
}

}  // namespace

SparseMatrix normalized_laplacian(const Faces& F, int num_vertices) {
  return shifted_normalized_laplacian(F, num_vertices, 0.0, "normalized_laplacian");
}

SparseMatrix scaled_laplacian(const Faces& F, int num_vertices) {
  // 2 L / lambda_max - I with the paper's lambda_max = 2 is exactly L - I.
  return shifted_normalized_laplacian(F, num_vertices, 1.0, "scaled_laplacian");
}

}  // namespace demea
