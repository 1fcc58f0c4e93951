// Skinning weights over distances along the surface, the node spacing and the leak measure
// (demea/geometry/skinning.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "demea/core/error.hpp"
#include "demea/geometry/surface_graph.hpp"
#include "demea/geometry/skinning.hpp"
#include "geometry/skinning_rows.hpp"

namespace demea {
namespace {

// The k-th nearest node lies about sqrt(k / pi) node spacings away on a surface: the walk goes
// this many times further, so that k nodes are found wherever the surface allows.
constexpr double kSearchRadiusFactor = 2.5;
constexpr double kLeakWeight = 0.05, kLeakDetour = 2.5;

double search_radius(const Vertices& nodes, int k) {
  return kSearchRadiusFactor * std::max(1.0, std::sqrt(static_cast<double>(k) / M_PI)) * median_node_spacing(nodes);
}

// Per vertex its k nearest nodes so far, (distance, node) in increasing order.
class NearestNodes {
 public:
  NearestNodes(int vertices, int k)
      : k_(k), entries_(static_cast<size_t>(vertices) * static_cast<size_t>(k)), counts_(static_cast<size_t>(vertices), 0) {}

  // Takes (distance, node) into v's k nearest unless k nodes are already at most as far (a node
  // offered after all others loses ties); returns whether it was taken.
  bool offer(int v, double distance, int node) {
    std::pair<double, int>* row = &entries_[static_cast<size_t>(v) * static_cast<size_t>(k_)];
    int& count = counts_[static_cast<size_t>(v)];
    if (count == k_ && row[k_ - 1].first <= distance) return false;
    int slot = count < k_ ? count++ : k_ - 1;
    row[slot] = {distance, node};
    for (; slot > 0 && row[slot] < row[slot - 1]; --slot) std::swap(row[slot], row[slot - 1]);
    return true;
  }
  int count(int v) const { return counts_[static_cast<size_t>(v)]; }
  const std::pair<double, int>& entry(int v, int j) const {
    return entries_[static_cast<size_t>(v) * static_cast<size_t>(k_) + static_cast<size_t>(j)];
  }

 private:
  int k_;
  std::vector<std::pair<double, int>> entries_;
  std::vector<int> counts_;
};

// Per vertex the k nodes nearest along the surface within `radius` (ties: the smaller node). A
// walk goes no further through a vertex that already has k nearer nodes (or as near, from earlier
// walks): each vertex beyond it is then as near to those k as well, so the result is that of
// full walks, at a fraction of their cost (the skinning was half the template of a 1M-vertex scan).
NearestNodes nearest_nodes_along_surface(const SurfaceGraph& graph, const Eigen::VectorXi& node_vertex, double radius,
                                         int k) {
  NearestNodes nearest(graph.num_vertices(), k);
  SurfaceWalker walker(graph);
  for (Eigen::Index l = 0; l < node_vertex.size(); ++l)
    walker.walk(node_vertex[l], radius, [&](int v, double d) { return nearest.offer(v, d, static_cast<int>(l)); });
  return nearest;
}

std::vector<char> vertices_in_faces(const Faces& F, Eigen::Index vertices) {
  std::vector<char> in_face(static_cast<size_t>(vertices), 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) in_face[static_cast<size_t>(F(f, c))] = 1;
  return in_face;
}

}  // namespace

double median_node_spacing(const Vertices& nodes) {
  const Eigen::Index n = nodes.rows();
  if (n < 2) return 0.0;
  std::vector<double> nearest(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  for (Eigen::Index l = 0; l < n; ++l)
    for (Eigen::Index m = 0; m < n; ++m)
      if (m != l) nearest[static_cast<size_t>(l)] = std::min(nearest[static_cast<size_t>(l)], (nodes.row(l) - nodes.row(m)).norm());
  std::nth_element(nearest.begin(), nearest.begin() + n / 2, nearest.end());
  return nearest[static_cast<size_t>(n / 2)];
}

Skinning compute_surface_skinning(const TriMesh& surface, const Eigen::VectorXi& representative,
                                  const Vertices& node_positions, const Eigen::VectorXi& node_vertex, int k) {
  Skinning skinning = detail::unfilled_skinning(surface.V, node_positions, k);
  skinning.kind = SkinningKind::Surface;
  k = skinning.k();
  const int n = surface.num_vertices();
  if (representative.size() != n || node_vertex.size() != node_positions.rows())
    throw Error("skinning", "the seam representatives or node vertices do not match the mesh and graph");
  const double two_sigma_squared = 2.0 * skinning.sigma * skinning.sigma;
  const SurfaceGraph graph = surface_graph(surface.V, surface.F);
  const NearestNodes nearest = nearest_nodes_along_surface(graph, node_vertex, search_radius(node_positions, k), k);
  std::vector<std::pair<double, int>> candidates;
  for (int v = 0; v < n; ++v) {
    if (representative[v] != v) continue;  // copied below
    const int take = nearest.count(v);
    if (take == 0 || two_sigma_squared <= 0.0) {
      detail::fill_euclidean_row(skinning, surface.V, node_positions, v, candidates);
      continue;
    }
    for (int j = 0; j < k; ++j) {
      const auto& [d, node] = nearest.entry(v, std::min(j, take - 1));
      skinning.nodes(v, j) = node;
      skinning.weights(v, j) = j < take ? std::exp(-d * d / two_sigma_squared) : 0.0;
    }
    detail::normalise_weights(skinning, v);
  }
  for (int v = 0; v < n; ++v)
    if (representative[v] != v) {
      skinning.nodes.row(v) = skinning.nodes.row(representative[v]);
      skinning.weights.row(v) = skinning.weights.row(representative[v]);
    }
  return skinning;
}

double skinning_leak_fraction(const TriMesh& surface, const Skinning& skinning, const Vertices& node_positions,
                              const Eigen::VectorXi& node_vertex) {
  const int n = surface.num_vertices();
  if (skinning.nodes.rows() != n || node_vertex.size() != node_positions.rows()) return 0.0;
  const SurfaceGraph graph = surface_graph(surface.V, surface.F);
  const std::vector<char> in_face = vertices_in_faces(surface.F, n);
  // Per node the surface vertices it moves, and a walk that ends once it has judged them all.
  std::vector<std::vector<std::pair<int, int>>> moved(static_cast<size_t>(node_positions.rows()));  // (vertex, slot)
  for (int v = 0; v < n; ++v)
    if (in_face[static_cast<size_t>(v)])
      for (int j = 0; j < skinning.k(); ++j) moved[static_cast<size_t>(skinning.nodes(v, j))].emplace_back(v, j);
  std::vector<double> leaked(static_cast<size_t>(n), 0.0);
  // Distance along the surface from the current node, infinity where its walk did not reach.
  std::vector<double> along(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  std::vector<char> awaited(static_cast<size_t>(n), 0);
  std::vector<int> reached;
  SurfaceWalker walker(graph);
  for (Eigen::Index l = 0; l < node_positions.rows(); ++l) {
    double farthest = 0.0;
    int pending = 0;
    for (const auto& [v, j] : moved[static_cast<size_t>(l)]) {
      farthest = std::max(farthest, (surface.V.row(v) - node_positions.row(l)).norm());
      if (!awaited[static_cast<size_t>(v)]) awaited[static_cast<size_t>(v)] = 1, ++pending;
    }
    walker.walk(node_vertex[l], kLeakDetour * farthest, [&](int v, double d) {
      along[static_cast<size_t>(v)] = d;
      reached.push_back(v);
      if (awaited[static_cast<size_t>(v)]) awaited[static_cast<size_t>(v)] = 0, --pending;
      return pending > 0;
    });
    for (const auto& [v, j] : moved[static_cast<size_t>(l)]) {
      const double straight = (surface.V.row(v) - node_positions.row(l)).norm();
      if (!(along[static_cast<size_t>(v)] <= kLeakDetour * straight)) leaked[static_cast<size_t>(v)] += skinning.weights(v, j);
      awaited[static_cast<size_t>(v)] = 0;
    }
    for (int v : reached) along[static_cast<size_t>(v)] = std::numeric_limits<double>::infinity();
    reached.clear();
  }
  long long counted = 0, leaking = 0;
  for (int v = 0; v < n; ++v) {
    if (!in_face[static_cast<size_t>(v)]) continue;
    ++counted;
    if (leaked[static_cast<size_t>(v)] > kLeakWeight) ++leaking;
  }
  return counted > 0 ? static_cast<double>(leaking) / static_cast<double>(counted) : 0.0;
}

}  // namespace demea
