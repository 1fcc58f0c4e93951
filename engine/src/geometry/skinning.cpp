#include "demea/geometry/skinning.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "demea/core/error.hpp"
#include "geometry/skinning_rows.hpp"

namespace demea {
namespace {

void require_finite(const Vertices& points, const std::string& what) {
  if (!points.allFinite()) throw Error("skinning", what + " contain a coordinate that is not finite");
}

}  // namespace

const char* skinning_kind_name(SkinningKind kind) {
  return kind == SkinningKind::Surface ? "surface" : "euclidean";
}

SkinningKind parse_skinning_kind(const std::string& text) {
  for (SkinningKind kind : {SkinningKind::Euclidean, SkinningKind::Surface})
    if (text == skinning_kind_name(kind)) return kind;
  throw Error("skinning", "'" + text + "' is not one of euclidean, surface");
}

int skinning_neighbours_for_level(int graph_level) {
  if (graph_level == 1) return 6;
  // The paper's level-2 count also on the deeper graph levels of large meshes (its graphs never
  // lie deeper): the nodes there are as far apart, relative to the mesh, as on level 2 of DFaust.
  if (graph_level >= 2) return 12;
  throw Error("skinning", "the embedded graph must be on hierarchy level 1 or deeper, got level " +
                              std::to_string(graph_level));
}

Skinning detail::unfilled_skinning(const Vertices& V, const Vertices& node_positions, int k) {
  const int num_nodes = static_cast<int>(node_positions.rows());
  const int num_vertices = static_cast<int>(V.rows());
  if (num_nodes == 0) throw Error("skinning", "the embedded graph has no nodes");
  if (num_vertices == 0) throw Error("skinning", "the mesh has no vertices");
  if (k < 1) throw Error("skinning", "need at least one neighbour per vertex, got k = " + std::to_string(k));
  require_finite(V, "mesh vertices");
  require_finite(node_positions, "graph nodes");
  k = std::min(k, num_nodes);

  Skinning skinning;
  skinning.sigma = (2.0 / 3.0) * max_vertex_distance(V) / std::sqrt(static_cast<double>(num_nodes));
  skinning.nodes.resize(num_vertices, k);
  skinning.weights.resize(num_vertices, k);
  return skinning;
}

void detail::fill_euclidean_row(Skinning& skinning, const Vertices& V, const Vertices& node_positions, int v,
                                std::vector<std::pair<double, int>>& candidates) {
  const int num_nodes = static_cast<int>(node_positions.rows());
  const int k = skinning.k();
  const double two_sigma_squared = 2.0 * skinning.sigma * skinning.sigma;
  candidates.resize(static_cast<size_t>(num_nodes));
  for (int l = 0; l < num_nodes; ++l) {
    candidates[static_cast<size_t>(l)] = {(node_positions.row(l) - V.row(v)).squaredNorm(), l};
  }
  // Pairs compare by distance, then by node index: ties go to the smaller index.
  std::partial_sort(candidates.begin(), candidates.begin() + k, candidates.end());
  for (int j = 0; j < k; ++j) {
    skinning.nodes(v, j) = candidates[static_cast<size_t>(j)].second;
    skinning.weights(v, j) = two_sigma_squared > 0.0 ? std::exp(-candidates[static_cast<size_t>(j)].first / two_sigma_squared) : 0.0;
  }
  normalise_weights(skinning, v);
}

Skinning compute_skinning(const Vertices& V, const Vertices& node_positions, int k) {
  Skinning skinning = detail::unfilled_skinning(V, node_positions, k);
  const int num_vertices = static_cast<int>(V.rows());
#pragma omp parallel
  {
    std::vector<std::pair<double, int>> candidates;  // (squared distance, node)
#pragma omp for schedule(static)
    for (int v = 0; v < num_vertices; ++v) detail::fill_euclidean_row(skinning, V, node_positions, v, candidates);
  }
  return skinning;
}

}  // namespace demea
