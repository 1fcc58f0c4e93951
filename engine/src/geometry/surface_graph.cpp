#include "demea/geometry/surface_graph.hpp"

#include <algorithm>
#include <limits>
#include <queue>
#include <string>
#include <utility>

#include "demea/core/error.hpp"

namespace demea {
namespace {

constexpr double kUnreached = std::numeric_limits<double>::infinity();
using QueueEntry = std::pair<double, int>;  // (distance, vertex)
using MinQueue = std::priority_queue<QueueEntry, std::vector<QueueEntry>, std::greater<QueueEntry>>;

}  // namespace

SurfaceGraph surface_graph(const Vertices& V, const Faces& F) {
  const auto edges = unique_edges(F);
  const int n = static_cast<int>(V.rows());
  SurfaceGraph graph;
  graph.offsets.assign(static_cast<size_t>(n) + 1, 0);
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    ++graph.offsets[static_cast<size_t>(edges(e, 0)) + 1];
    ++graph.offsets[static_cast<size_t>(edges(e, 1)) + 1];
  }
  for (int v = 0; v < n; ++v) graph.offsets[static_cast<size_t>(v) + 1] += graph.offsets[static_cast<size_t>(v)];
  graph.neighbours.resize(static_cast<size_t>(graph.offsets.back()));
  graph.lengths.resize(graph.neighbours.size());
  std::vector<int> fill(graph.offsets.begin(), graph.offsets.end() - 1);
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    const int a = edges(e, 0), b = edges(e, 1);
    const double length = (V.row(a) - V.row(b)).norm();
    for (const auto& [from, to] : {std::pair{a, b}, std::pair{b, a}}) {
      const auto slot = static_cast<size_t>(fill[static_cast<size_t>(from)]++);
      graph.neighbours[slot] = to;
      graph.lengths[slot] = length;
    }
  }
  return graph;
}

NearestSources nearest_sources(const SurfaceGraph& graph, const std::vector<int>& sources) {
  const auto n = static_cast<size_t>(graph.num_vertices());
  NearestSources nearest{std::vector<double>(n, kUnreached), std::vector<int>(n, -1)};
  MinQueue queue;
  for (size_t s = 0; s < sources.size(); ++s) {
    const auto v = static_cast<size_t>(sources[s]);
    if (nearest.distance[v] == 0.0) continue;  // a repeated source keeps its first index
    nearest.distance[v] = 0.0;
    nearest.source_of[v] = static_cast<int>(s);
    queue.push({0.0, sources[s]});
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > nearest.distance[static_cast<size_t>(v)]) continue;
    for (int k = graph.offsets[static_cast<size_t>(v)]; k < graph.offsets[static_cast<size_t>(v) + 1]; ++k) {
      const auto w = static_cast<size_t>(graph.neighbours[static_cast<size_t>(k)]);
      const double nd = d + graph.lengths[static_cast<size_t>(k)];
      if (nd < nearest.distance[w]) {
        nearest.distance[w] = nd;
        nearest.source_of[w] = nearest.source_of[static_cast<size_t>(v)];
        queue.push({nd, static_cast<int>(w)});
      }
    }
  }
  return nearest;
}

std::vector<int> farthest_point_sites(const SurfaceGraph& graph, const Vertices& V, const std::vector<int>& vertices,
                                      int count, std::vector<int>& site_of) {
  if (count < 1 || count > static_cast<int>(vertices.size()))
    throw Error("farthest_point_sites", "cannot place " + std::to_string(count) + " sites on " +
                                            std::to_string(vertices.size()) + " vertices");
  const int n = graph.num_vertices();
  std::vector<double> distance(static_cast<size_t>(n), kUnreached);
  site_of.assign(static_cast<size_t>(n), -1);
  // Grows the sites' cells from `source` (site `site`): a vertex changes cell when it is nearer.
  auto grow = [&](int source, int site) {
    MinQueue queue;
    distance[static_cast<size_t>(source)] = 0.0;
    site_of[static_cast<size_t>(source)] = site;
    queue.push({0.0, source});
    while (!queue.empty()) {
      const auto [d, v] = queue.top();
      queue.pop();
      if (d > distance[static_cast<size_t>(v)]) continue;
      for (int k = graph.offsets[static_cast<size_t>(v)]; k < graph.offsets[static_cast<size_t>(v) + 1]; ++k) {
        const int w = graph.neighbours[static_cast<size_t>(k)];
        const double nd = d + graph.lengths[static_cast<size_t>(k)];
        if (nd < distance[static_cast<size_t>(w)]) {
          distance[static_cast<size_t>(w)] = nd;
          site_of[static_cast<size_t>(w)] = site;
          queue.push({nd, w});
        }
      }
    }
  };
  auto farthest = [&]() {
    int best = vertices.front();
    for (int v : vertices)
      if (distance[static_cast<size_t>(v)] > distance[static_cast<size_t>(best)]) best = v;
    return best;
  };

  Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
  for (int v : vertices) centroid += V.row(v);
  centroid /= static_cast<double>(vertices.size());
  int start = vertices.front();
  for (int v : vertices)
    if ((V.row(v) - centroid).squaredNorm() < (V.row(start) - centroid).squaredNorm()) start = v;
  grow(start, 0);
  const int first = farthest();
  std::fill(distance.begin(), distance.end(), kUnreached);
  std::fill(site_of.begin(), site_of.end(), -1);

  std::vector<int> sites;
  sites.reserve(static_cast<size_t>(count));
  for (int next = first; static_cast<int>(sites.size()) < count; next = farthest()) {
    // Vertices no site reaches yet (another part) are infinitely far, so every part gets a site
    // before any part gets a second.
    grow(next, static_cast<int>(sites.size()));
    sites.push_back(next);
  }
  return sites;
}

}  // namespace demea
