#include "demea/geometry/mesh.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "demea/core/error.hpp"

namespace demea {

void validate_mesh(const TriMesh& mesh, const std::string& where) {
  if (mesh.F.rows() == 0) throw Error(where, "mesh has no triangles");
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    if (!mesh.V.row(i).allFinite())
      throw Error(where, "vertex " + std::to_string(i) + " has a NaN or infinite coordinate");
  }
  const Eigen::Index n = mesh.V.rows();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int index = mesh.F(f, k);
      if (index < 0 || index >= n)
        throw Error(where, "face " + std::to_string(f) + " uses vertex index " +
                               std::to_string(index) + ", out of range for " + std::to_string(n) +
                               " vertices");
    }
  }
}

double max_vertex_distance(const Vertices& V) {
  // Exact, with pruning: |p_i - p_j| <= r_i + r_j for r the distance to the centroid, so with the
  // points sorted by r (largest first) a pair, and then a whole row, is skipped once r_i + r_j
  // cannot beat the best distance found. Typical meshes test a few rows instead of N^2 / 2 pairs.
  const Eigen::Index n = V.rows();
  if (n < 2) return 0.0;
  const Eigen::RowVector3d centroid = V.colwise().mean();
  std::vector<std::pair<double, Eigen::Index>> by_radius(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) by_radius[static_cast<size_t>(i)] = {(V.row(i) - centroid).norm(), i};
  std::sort(by_radius.begin(), by_radius.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  Vertices sorted(n, 3);
  std::vector<double> radius(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    sorted.row(i) = V.row(by_radius[static_cast<size_t>(i)].second);
    radius[static_cast<size_t>(i)] = by_radius[static_cast<size_t>(i)].first;
  }
  const double* xyz = sorted.data();  // row-major: plain loops stay fast in Debug builds too
  double best = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (2.0 * radius[static_cast<size_t>(i)] <= best) break;  // rows below pair smaller radii only
    const double xi = xyz[3 * i], yi = xyz[3 * i + 1], zi = xyz[3 * i + 2];
    double best_squared = best * best;
    for (Eigen::Index j = i + 1; j < n; ++j) {
      if (radius[static_cast<size_t>(i)] + radius[static_cast<size_t>(j)] <= best) break;
      const double dx = xyz[3 * j] - xi, dy = xyz[3 * j + 1] - yi, dz = xyz[3 * j + 2] - zi;
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (d2 > best_squared) {
        best_squared = d2;
        best = std::sqrt(d2);
      }
    }
  }
  return best;
}

Vertices vertex_normals(const Vertices& V, const Faces& F) {
  Vertices N = Vertices::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::RowVector3d n = (b - a).cross(c - a).transpose();  // length: twice the area
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n;
  }
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    const double length = N.row(i).norm();
    if (length > 0)
      N.row(i) /= length;
    else
      N.row(i) << 0, 0, 1;
  }
  return N;
}

Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> unique_edges(const Faces& F) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(static_cast<size_t>(F.rows()) * 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a != b) edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> E(static_cast<Eigen::Index>(edges.size()), 2);
  for (size_t e = 0; e < edges.size(); ++e) {
    E(static_cast<Eigen::Index>(e), 0) = edges[e].first;
    E(static_cast<Eigen::Index>(e), 1) = edges[e].second;
  }
  return E;
}

}  // namespace demea
