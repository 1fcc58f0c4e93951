// Skinning of mesh vertices to embedded-graph nodes: true nearest nodes, the paper's sigma,
// normalised Gaussian weights, ties, and the far-away fallback.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "demea/core/error.hpp"
#include "demea/geometry/skinning.hpp"
#include "test_meshes.hpp"

namespace {

using demea::Skinning;
using demea::Vertices;
namespace tm = demea::testing;

Vertices every_nth_row(const Vertices& V, int step) {
  Vertices picked((V.rows() + step - 1) / step, 3);
  for (Eigen::Index i = 0; i < picked.rows(); ++i) picked.row(i) = V.row(i * step);
  return picked;
}

// Nodes shifted off the surface so no node coincides with a vertex.
Vertices graph_nodes_for(const Vertices& V, int step) {
  Vertices nodes = every_nth_row(V, step);
  nodes.col(0).array() += 0.013;
  nodes.col(2).array() -= 0.007;
  return nodes;
}

TEST(Skinning, NeighboursAreTheTrueNearestNodesInDistanceOrder) {
  const Vertices V = tm::lumpy_sphere(3).V;
  const Vertices nodes = graph_nodes_for(V, 7);
  const int k = 6;
  const Skinning skinning = demea::compute_skinning(V, nodes, k);
  ASSERT_EQ(skinning.k(), k);
  ASSERT_EQ(skinning.nodes.rows(), V.rows());
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    std::vector<int> order(nodes.rows());
    std::iota(order.begin(), order.end(), 0);
    const auto distance = [&](int l) { return (nodes.row(l) - V.row(v)).norm(); };
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return distance(a) < distance(b); });
    for (int j = 0; j < k; ++j) EXPECT_EQ(skinning.nodes(v, j), order[j]) << "vertex " << v;
  }
}

TEST(Skinning, WeightsArePositiveSumToOneAndDecreaseWithDistance) {
  const Vertices V = tm::body_like(600).V;
  const Vertices nodes = graph_nodes_for(V, 11);
  const Skinning skinning = demea::compute_skinning(V, nodes, 12);
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    EXPECT_NEAR(skinning.weights.row(v).sum(), 1.0, 1e-12);
    for (int j = 0; j < skinning.k(); ++j) {
      EXPECT_GT(skinning.weights(v, j), 0.0);
      if (j > 0) {
        EXPECT_LE(skinning.weights(v, j), skinning.weights(v, j - 1));
      }
    }
  }
}

TEST(Skinning, SigmaAndWeightsFollowThePaperOnAHandMadeCase) {
  Vertices V(3, 3);
  V << 3, 0, 0, 0, 4, 0, 0, 0, 0;  // d_max = 5, between the first two vertices
  Vertices nodes(4, 3);
  nodes << 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3;
  const Skinning skinning = demea::compute_skinning(V, nodes, 4);
  const double sigma = (2.0 / 3.0) * 5.0 / std::sqrt(4.0);
  EXPECT_DOUBLE_EQ(skinning.sigma, sigma);
  // Vertex 2 sits on node 0: distances 0, 1, 2, 3.
  EXPECT_EQ(skinning.nodes.row(2), (Eigen::RowVector4i() << 0, 1, 2, 3).finished());
  double total = 0;
  std::vector<double> expected;
  for (int d = 0; d < 4; ++d) {
    expected.push_back(std::exp(-d * d / (2 * sigma * sigma)));
    total += expected.back();
  }
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(skinning.weights(2, j), expected[j] / total, 1e-15);
}

TEST(Skinning, EqualDistancesGoToTheSmallerNodeIndex) {
  Vertices V(2, 3);
  V << 0, 0, 0, 0, 0, 1;
  Vertices nodes(3, 3);
  nodes << 2, 0, 0, 0, -1, 0, 0, 1, 0;  // nodes 1 and 2 are equally close to vertex 0
  const Skinning skinning = demea::compute_skinning(V, nodes, 3);
  EXPECT_EQ(skinning.nodes.row(0), (Eigen::RowVector3i() << 1, 2, 0).finished());
  EXPECT_EQ(skinning.weights(0, 0), skinning.weights(0, 1));
}

TEST(Skinning, MoreNeighboursThanNodesUsesEveryNode) {
  const Vertices V = tm::icosphere(1).V;
  const Vertices nodes = graph_nodes_for(V, 10);  // 5 nodes
  const Skinning skinning = demea::compute_skinning(V, nodes, 12);
  EXPECT_EQ(skinning.k(), nodes.rows());
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    std::vector<int> used(skinning.nodes.row(v).data(), skinning.nodes.row(v).data() + skinning.k());
    std::sort(used.begin(), used.end());
    EXPECT_EQ(used, (std::vector<int>{0, 1, 2, 3, 4}));
  }
}

TEST(Skinning, FarAwayVertexFallsBackToItsNearestNode) {
  Vertices V(2, 3);
  V << 0, 0, 0, 1, 0, 0;  // d_max = 1, one node: sigma = 2/3, so exp(-1e12 / ...) underflows
  Vertices nodes(2, 3);
  nodes << 1e6, 0, 0, 1e6, 1, 0;
  const Skinning skinning = demea::compute_skinning(V, nodes, 2);
  for (int v = 0; v < 2; ++v) {
    EXPECT_EQ(skinning.nodes(v, 0), 0);
    EXPECT_EQ(skinning.weights(v, 0), 1.0);
    EXPECT_EQ(skinning.weights(v, 1), 0.0);
  }
}

TEST(Skinning, RigidMotionOfAllNodesMovesEveryVertexRigidly) {
  const Vertices V = tm::lumpy_sphere(2).V;
  const Vertices nodes = graph_nodes_for(V, 9);
  const Skinning skinning = demea::compute_skinning(V, nodes, 6);
  const Eigen::RowVector3d shift(0.3, -1.2, 2.5);
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    Eigen::RowVector3d moved = Eigen::RowVector3d::Zero();
    for (int j = 0; j < skinning.k(); ++j) moved += skinning.weights(v, j) * (V.row(v) + shift);
    EXPECT_LT((moved - (V.row(v) + shift)).norm(), 1e-12);
  }
}

TEST(Skinning, Deterministic) {
  const Vertices V = tm::body_like(400).V;
  const Vertices nodes = graph_nodes_for(V, 13);
  const Skinning a = demea::compute_skinning(V, nodes, 12);
  const Skinning b = demea::compute_skinning(V, nodes, 12);
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.sigma, b.sigma);
}

TEST(Skinning, NeighbourCountPerGraphLevel) {
  EXPECT_EQ(demea::skinning_neighbours_for_level(1), 6);
  EXPECT_EQ(demea::skinning_neighbours_for_level(2), 12);
  EXPECT_THROW(demea::skinning_neighbours_for_level(0), demea::Error);
  EXPECT_EQ(demea::skinning_neighbours_for_level(3), 12);  // large meshes' deeper graphs
}

TEST(Skinning, RejectsBadInput) {
  const Vertices V = tm::icosphere(0).V;
  EXPECT_THROW(demea::compute_skinning(V, Vertices(0, 3), 6), demea::Error);
  EXPECT_THROW(demea::compute_skinning(V, V, 0), demea::Error);
  Vertices broken = V;
  broken(3, 1) = std::nan("");
  EXPECT_THROW(demea::compute_skinning(broken, V, 6), demea::Error);
  EXPECT_THROW(demea::compute_skinning(V, broken, 6), demea::Error);
}

}  // namespace
