// Graph Laplacians for Chebyshev convolutions: structure, null vector, spectrum, isolated vertices.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "demea/core/error.hpp"
#include "demea/geometry/laplacian.hpp"
#include "test_meshes.hpp"

namespace {

using demea::SparseMatrix;
using demea::TriMesh;
namespace tm = demea::testing;

std::vector<int> degrees(const TriMesh& mesh, int num_vertices) {
  std::vector<std::set<int>> neighbours(num_vertices);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      neighbours[a].insert(b);
      neighbours[b].insert(a);
    }
  std::vector<int> degree;
  for (const auto& set : neighbours) degree.push_back(static_cast<int>(set.size()));
  return degree;
}

Eigen::VectorXd sqrt_degrees(const std::vector<int>& degree) {
  Eigen::VectorXd root(static_cast<Eigen::Index>(degree.size()));
  for (size_t i = 0; i < degree.size(); ++i) root[static_cast<Eigen::Index>(i)] = std::sqrt(degree[i]);
  return root;
}

TEST(Laplacian, SymmetricWithUnitDiagonalAndDegreeWeightedEdges) {
  const TriMesh mesh = tm::lumpy_sphere(1);
  const int n = mesh.num_vertices();
  const SparseMatrix L = demea::normalized_laplacian(mesh.F, n);
  ASSERT_EQ(L.rows(), n);
  ASSERT_EQ(L.cols(), n);
  const Eigen::MatrixXd dense = L;
  EXPECT_EQ(dense, dense.transpose());  // exactly symmetric
  const std::vector<int> degree = degrees(mesh, n);
  long long degree_sum = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(dense(i, i), 1.0);
    degree_sum += degree[i];
  }
  EXPECT_EQ(L.nonZeros(), n + degree_sum);  // diagonal plus both directions of each edge
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1);
    EXPECT_DOUBLE_EQ(dense(a, b), -1.0 / std::sqrt(double(degree[a]) * degree[b]));
  }
}

TEST(Laplacian, SquareRootDegreeVectorIsInTheNullSpace) {
  const TriMesh mesh = tm::two_components();
  const int n = mesh.num_vertices();
  const SparseMatrix L = demea::normalized_laplacian(mesh.F, n);
  const Eigen::VectorXd residual = L * sqrt_degrees(degrees(mesh, n));
  EXPECT_LT(residual.lpNorm<Eigen::Infinity>(), 1e-12);
}

TEST(Laplacian, SpectrumLiesInZeroToTwoWithOneZeroPerComponent) {
  const TriMesh mesh = tm::two_components();
  const Eigen::MatrixXd L = demea::normalized_laplacian(mesh.F, mesh.num_vertices());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(L);
  ASSERT_EQ(solver.info(), Eigen::Success);
  const Eigen::VectorXd eigenvalues = solver.eigenvalues();  // ascending
  EXPECT_GT(eigenvalues.minCoeff(), -1e-10);
  EXPECT_LT(eigenvalues.maxCoeff(), 2.0 + 1e-10);
  EXPECT_NEAR(eigenvalues[0], 0.0, 1e-10);
  EXPECT_NEAR(eigenvalues[1], 0.0, 1e-10);
  EXPECT_GT(eigenvalues[2], 1e-3);  // exactly two components
}

TEST(Laplacian, ScaledIsLMinusIdentityWithSpectrumInMinusOneToOne) {
  const TriMesh mesh = tm::icosphere(1);
  const int n = mesh.num_vertices();
  const SparseMatrix L = demea::normalized_laplacian(mesh.F, n);
  const SparseMatrix scaled = demea::scaled_laplacian(mesh.F, n);
  const Eigen::MatrixXd difference =
      Eigen::MatrixXd(scaled) - (Eigen::MatrixXd(L) - Eigen::MatrixXd::Identity(n, n));
  EXPECT_EQ(difference.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(scaled.nonZeros(), L.nonZeros() - n);  // the zero diagonal is not stored
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver{Eigen::MatrixXd(scaled)};
  EXPECT_GT(solver.eigenvalues().minCoeff(), -1.0 - 1e-10);
  EXPECT_LT(solver.eigenvalues().maxCoeff(), 1.0 + 1e-10);
}

TEST(Laplacian, IsolatedVertexHasAnEmptyRow) {
  const TriMesh mesh = tm::grid(2, 2);
  const int n = mesh.num_vertices() + 1;  // the last vertex is in no face
  const SparseMatrix L = demea::normalized_laplacian(mesh.F, n);
  const SparseMatrix scaled = demea::scaled_laplacian(mesh.F, n);
  EXPECT_EQ(L.outerIndexPtr()[n] - L.outerIndexPtr()[n - 1], 0);
  EXPECT_EQ(Eigen::MatrixXd(L).col(n - 1).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(scaled.coeff(n - 1, n - 1), -1.0);  // 2 L / 2 - I on a zero row
  EXPECT_EQ(scaled.outerIndexPtr()[n] - scaled.outerIndexPtr()[n - 1], 1);
}

TEST(Laplacian, DegenerateFacesAddNoSelfLoops) {
  demea::Faces F(2, 3);
  F << 0, 1, 2, 2, 2, 3;  // the second face only adds the edge 2-3
  const Eigen::MatrixXd L = demea::normalized_laplacian(F, 4);
  EXPECT_EQ(L(2, 2), 1.0);
  EXPECT_DOUBLE_EQ(L(2, 3), -1.0 / std::sqrt(3.0 * 1.0));
}

TEST(Laplacian, Deterministic) {
  const TriMesh mesh = tm::body_like(300);
  const SparseMatrix a = demea::normalized_laplacian(mesh.F, mesh.num_vertices());
  const SparseMatrix b = demea::normalized_laplacian(mesh.F, mesh.num_vertices());
  ASSERT_EQ(a.nonZeros(), b.nonZeros());
  for (int i = 0; i <= a.rows(); ++i) ASSERT_EQ(a.outerIndexPtr()[i], b.outerIndexPtr()[i]);
  for (int i = 0; i < a.nonZeros(); ++i) {
    ASSERT_EQ(a.innerIndexPtr()[i], b.innerIndexPtr()[i]);
    ASSERT_EQ(a.valuePtr()[i], b.valuePtr()[i]);
  }
}

TEST(Laplacian, RejectsFaceIndicesOutOfRange) {
  const TriMesh mesh = tm::grid(2, 2);
  EXPECT_THROW(demea::normalized_laplacian(mesh.F, mesh.num_vertices() - 1), demea::Error);
  demea::Faces negative = mesh.F;
  negative(0, 0) = -1;
  EXPECT_THROW(demea::scaled_laplacian(negative, mesh.num_vertices()), demea::Error);
}

}  // namespace
