// Skinning of mesh vertices to embedded-graph nodes: true nearest nodes, the paper's sigma,
// normalised Gaussian weights, ties, and the far-away fallback; the surface skinning against
// full, unpruned walks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>
#include <sstream>
#include <string>
#include <utility>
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

// ---- Surface skinning against full walks ---------------------------------------------------
// compute_surface_skinning stops each node's walk at vertices that already hold k nodes at most
// as near (56bb63b). The reference below is written from the contract in skinning.hpp the plain
// way: per node a full Dijkstra over the mesh edges (no radius, nothing pruned), then per vertex
// every node within the search radius sorted by (distance, node index) and the first k kept.

using demea::TriMesh;
using Adjacency = std::vector<std::vector<std::pair<int, double>>>;  // (neighbour, edge length)

Adjacency edge_adjacency(const TriMesh& mesh) {
  Adjacency adjacency(static_cast<size_t>(mesh.V.rows()));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = mesh.F(f, c), b = mesh.F(f, (c + 1) % 3);
      const double length = (mesh.V.row(a) - mesh.V.row(b)).norm();
      adjacency[static_cast<size_t>(a)].emplace_back(b, length);  // an edge twice is harmless
      adjacency[static_cast<size_t>(b)].emplace_back(a, length);
    }
  return adjacency;
}

// Distance along the edges from `source` to every vertex (infinity where no path goes).
std::vector<double> full_dijkstra(const Adjacency& adjacency, int source) {
  std::vector<double> distance(adjacency.size(), std::numeric_limits<double>::infinity());
  std::priority_queue<std::pair<double, int>, std::vector<std::pair<double, int>>, std::greater<>> queue;
  distance[static_cast<size_t>(source)] = 0.0;
  queue.push({0.0, source});
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > distance[static_cast<size_t>(v)]) continue;
    for (const auto& [w, length] : adjacency[static_cast<size_t>(v)])
      if (d + length < distance[static_cast<size_t>(w)]) {
        distance[static_cast<size_t>(w)] = d + length;
        queue.push({d + length, w});
      }
  }
  return distance;
}

struct SurfaceReference {
  Eigen::MatrixXi nodes;     // -1 marks a padding entry (fewer than k nodes in reach)
  Eigen::MatrixXd weights;
  int euclidean_rows = 0;    // representatives no node reaches within the radius
  int short_rows = 0;        // representatives with 0 < reached < k
  int ties_at_the_cut = 0;   // representatives whose k-th and (k+1)-th nodes are equally far
};

// Weights exp(-d^2 / (2 sigma^2)) for the first `take` of the sorted (distance, node) pairs, where
// `squared` says whether the pairs hold squared distances; normalised, or 1 on the first if all
// underflow.
void reference_row(SurfaceReference& out, int v, const std::vector<std::pair<double, int>>& sorted, int take,
                   bool squared, double sigma) {
  const int k = static_cast<int>(out.nodes.cols());
  double total = 0.0;
  for (int j = 0; j < k; ++j) {
    if (j < take) {
      const double d2 = squared ? sorted[static_cast<size_t>(j)].first
                                : sorted[static_cast<size_t>(j)].first * sorted[static_cast<size_t>(j)].first;
      out.nodes(v, j) = sorted[static_cast<size_t>(j)].second;
      out.weights(v, j) = std::exp(-d2 / (2.0 * sigma * sigma));
    } else {
      out.nodes(v, j) = -1;
      out.weights(v, j) = 0.0;
    }
    total += out.weights(v, j);
  }
  if (total > 0.0) {
    out.weights.row(v) /= total;
  } else {
    out.weights.row(v).setZero();
    out.weights(v, 0) = 1.0;
  }
}

SurfaceReference reference_surface_skinning(const TriMesh& mesh, const Eigen::VectorXi& representative,
                                            const Eigen::VectorXi& node_vertex, int k) {
  const int n = static_cast<int>(mesh.V.rows());
  const int num_nodes = static_cast<int>(node_vertex.size());
  Vertices node_positions(num_nodes, 3);
  for (int l = 0; l < num_nodes; ++l) node_positions.row(l) = mesh.V.row(node_vertex[l]);
  k = std::min(k, num_nodes);
  const double sigma = (2.0 / 3.0) * demea::max_vertex_distance(mesh.V) / std::sqrt(static_cast<double>(num_nodes));
  // The search radius of surface_skinning.cpp: 2.5 x max(1, sqrt(k / pi)) node spacings.
  const double radius = 2.5 * std::max(1.0, std::sqrt(k / M_PI)) * demea::median_node_spacing(node_positions);
  const Adjacency adjacency = edge_adjacency(mesh);
  std::vector<std::vector<double>> along;  // along[l][v]
  for (int l = 0; l < num_nodes; ++l) along.push_back(full_dijkstra(adjacency, node_vertex[l]));

  SurfaceReference out;
  out.nodes.resize(n, k);
  out.weights.resize(n, k);
  for (int v = 0; v < n; ++v) {
    if (representative[v] != v) continue;
    std::vector<std::pair<double, int>> reached;
    for (int l = 0; l < num_nodes; ++l)
      if (along[static_cast<size_t>(l)][static_cast<size_t>(v)] <= radius)
        reached.emplace_back(along[static_cast<size_t>(l)][static_cast<size_t>(v)], l);
    std::sort(reached.begin(), reached.end());  // by distance, then the smaller node
    const int count = static_cast<int>(reached.size());
    if (count == 0) {
      ++out.euclidean_rows;
      std::vector<std::pair<double, int>> straight;
      for (int l = 0; l < num_nodes; ++l)
        straight.emplace_back((node_positions.row(l) - mesh.V.row(v)).squaredNorm(), l);
      std::sort(straight.begin(), straight.end());
      reference_row(out, v, straight, k, true, sigma);
      continue;
    }
    if (count < k) ++out.short_rows;
    if (count > k && reached[static_cast<size_t>(k - 1)].first == reached[static_cast<size_t>(k)].first)
      ++out.ties_at_the_cut;
    reference_row(out, v, reached, std::min(k, count), false, sigma);
  }
  for (int v = 0; v < n; ++v)
    if (representative[v] != v) {
      out.nodes.row(v) = out.nodes.row(representative[v]);
      out.weights.row(v) = out.weights.row(representative[v]);
    }
  return out;
}

// Runs compute_surface_skinning and compares it with the reference: the reached nodes exactly,
// every weight to 1e-12. A padding entry must carry weight 0 on one of the row's reached nodes.
SurfaceReference expect_surface_skinning_matches_full_walks(const TriMesh& mesh, const Eigen::VectorXi& representative,
                                                            const Eigen::VectorXi& node_vertex, int k,
                                                            const std::string& what) {
  SCOPED_TRACE(what + ", k = " + std::to_string(k));
  Vertices node_positions(node_vertex.size(), 3);
  for (Eigen::Index l = 0; l < node_vertex.size(); ++l) node_positions.row(l) = mesh.V.row(node_vertex[l]);
  const Skinning got = demea::compute_surface_skinning(mesh, representative, node_positions, node_vertex, k);
  const SurfaceReference want = reference_surface_skinning(mesh, representative, node_vertex, k);
  EXPECT_EQ(got.kind, demea::SkinningKind::Surface);
  EXPECT_DOUBLE_EQ(got.sigma, (2.0 / 3.0) * demea::max_vertex_distance(mesh.V) /
                                  std::sqrt(static_cast<double>(node_vertex.size())));
  EXPECT_EQ(got.nodes.rows(), mesh.V.rows());
  EXPECT_EQ(got.k(), want.nodes.cols());
  if (got.nodes.rows() != mesh.V.rows() || got.k() != want.nodes.cols()) return want;
  int mismatched = 0;
  std::string first;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    bool ok = true;
    for (int j = 0; j < got.k(); ++j) {
      if (want.nodes(v, j) >= 0) {
        ok = ok && got.nodes(v, j) == want.nodes(v, j);
      } else {
        bool reached = false;
        for (int i = 0; i < j; ++i) reached = reached || got.nodes(v, j) == want.nodes(v, i);
        ok = ok && reached;
      }
      ok = ok && std::abs(got.weights(v, j) - want.weights(v, j)) <= 1e-12;
    }
    if (ok) continue;
    if (mismatched++ == 0) {
      std::ostringstream message;
      message << "vertex " << v << ": nodes " << got.nodes.row(v) << " weights " << got.weights.row(v)
              << "; expected nodes " << want.nodes.row(v) << " weights " << want.weights.row(v);
      first = message.str();
    }
  }
  EXPECT_EQ(mismatched, 0) << "first: " << first;
  return want;
}

// The lumpy sphere with nodes, a long strip with two nodes at one end (its far end is out of the
// radius: Euclidean rows; near the nodes fewer than k), a sheet with no node (Euclidean rows), a
// loose vertex and a seam duplicate of a sphere vertex.
struct Scene {
  TriMesh mesh;
  Eigen::VectorXi representative, node_vertex;
};

Scene lumpy_scene() {
  const TriMesh sphere = tm::lumpy_sphere(2);
  TriMesh strip = tm::grid(24, 1);
  strip.V.col(0) *= 6.0;
  strip.V.rowwise() += Eigen::RowVector3d(2.5, 0.0, 0.1);
  TriMesh sheet = tm::grid(3, 3);
  sheet.V.rowwise() += Eigen::RowVector3d(-0.5, -0.5, 2.5);
  const TriMesh parts = tm::concatenate({sphere, strip, sheet});
  const int sphere_n = static_cast<int>(sphere.V.rows()), strip_start = sphere_n;
  Scene scene;
  scene.mesh.F = parts.F;
  scene.mesh.V.resize(parts.V.rows() + 2, 3);
  scene.mesh.V.topRows(parts.V.rows()) = parts.V;
  const int loose = static_cast<int>(parts.V.rows()), duplicate = loose + 1, duplicated = 4;
  scene.mesh.V.row(loose) = Eigen::RowVector3d(0.2, 3.0, -0.4);
  scene.mesh.V.row(duplicate) = sphere.V.row(duplicated);
  scene.representative = Eigen::VectorXi::LinSpaced(scene.mesh.V.rows(), 0, static_cast<int>(scene.mesh.V.rows()) - 1);
  scene.representative[duplicate] = duplicated;
  std::vector<int> vertices;
  for (int v = 0; v < sphere_n; v += 9) vertices.push_back(v);
  vertices.push_back(strip_start);       // strip corner (0, 0)
  vertices.push_back(strip_start + 25);  // strip corner (0, 1)
  // Node order unlike vertex order, so that ties go by node index, not by vertex.
  const int L = static_cast<int>(vertices.size());
  scene.node_vertex.resize(L);
  for (int l = 0; l < L; ++l) scene.node_vertex[l] = vertices[static_cast<size_t>((7 * l + 3) % L)];
  return scene;
}

Eigen::VectorXi identity_representatives(const TriMesh& mesh) {
  return Eigen::VectorXi::LinSpaced(mesh.V.rows(), 0, static_cast<int>(mesh.V.rows()) - 1);
}

const std::vector<int> kSurfaceKs = {1, 2, 6, 12, 40};  // 40: more than any mesh's nodes

TEST(SurfaceSkinning, MatchesFullWalksOnALumpySphereWithStripSheetAndLooseVertices) {
  const Scene scene = lumpy_scene();
  ASSERT_EQ(scene.node_vertex.size(), 20);
  for (int k : kSurfaceKs) {
    const SurfaceReference want = expect_surface_skinning_matches_full_walks(scene.mesh, scene.representative,
                                                                             scene.node_vertex, k, "lumpy scene");
    if (k == 6) {  // the cases the test is for do occur
      EXPECT_GT(want.euclidean_rows, 16 + 1);  // the sheet (16), the loose vertex, the strip's far end
      EXPECT_GT(want.short_rows, 0);
    }
  }
}

TEST(SurfaceSkinning, MatchesFullWalksOnAJitteredGrid) {
  TriMesh mesh = tm::grid(14, 14);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {  // deterministic jitter, up to 0.3 spacings
    const double t = static_cast<double>(v);
    mesh.V(v, 0) += 0.3 / 14.0 * std::sin(12.9898 * t);
    mesh.V(v, 1) += 0.3 / 14.0 * std::sin(78.233 * t + 1.0);
    mesh.V(v, 2) = 0.05 * std::sin(37.719 * t + 2.0);
  }
  Eigen::VectorXi node_vertex((mesh.V.rows() + 10) / 11);
  for (Eigen::Index l = 0; l < node_vertex.size(); ++l)
    node_vertex[l] = static_cast<int>((l * 11 * 7) % mesh.V.rows());  // scattered, each vertex once
  std::vector<int> distinct(node_vertex.data(), node_vertex.data() + node_vertex.size());
  std::sort(distinct.begin(), distinct.end());
  ASSERT_EQ(std::unique(distinct.begin(), distinct.end()), distinct.end());
  for (int k : kSurfaceKs)
    expect_surface_skinning_matches_full_walks(mesh, identity_representatives(mesh), node_vertex, k, "jittered grid");
}

TEST(SurfaceSkinning, MatchesFullWalksWhereNodesAreEquallyFar) {
  // Unit spacing, nodes every third vertex both ways: many vertices have nodes at exactly equal
  // edge distance, also at the k-th place, where the smaller node index must win.
  TriMesh mesh = tm::grid(12, 12);
  mesh.V *= 12.0;
  std::vector<int> lattice;
  for (int j = 0; j <= 12; j += 3)
    for (int i = 0; i <= 12; i += 3) lattice.push_back(j * 13 + i);
  for (bool reversed : {false, true}) {
    std::vector<int> order = lattice;
    if (reversed) std::reverse(order.begin(), order.end());
    const Eigen::VectorXi node_vertex =
        Eigen::Map<const Eigen::VectorXi>(order.data(), static_cast<Eigen::Index>(order.size()));
    int ties = 0;
    for (int k : kSurfaceKs)
      ties += expect_surface_skinning_matches_full_walks(mesh, identity_representatives(mesh), node_vertex, k,
                                                         reversed ? "tie grid, nodes reversed" : "tie grid")
                  .ties_at_the_cut;
    EXPECT_GT(ties, 20);
  }
}

}  // namespace
