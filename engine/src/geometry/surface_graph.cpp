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

// The vertex of a list farthest from the sites so far (ties: the earlier in the list), by the
// maximum of each block of the list: a new site changes the distances of its own cell only, so
// only the blocks that cell touches are scanned again (a scan of the whole list per site was 15%
// of the template of a million-vertex scan). The list's vertices must be distinct.
class FarthestInList {
 public:
  FarthestInList(const std::vector<int>& vertices, const std::vector<double>& distance)
      : vertices_(vertices), distance_(distance), block_of_(distance.size(), -1),
        farthest_in_block_((vertices.size() + kBlock - 1) / kBlock), stale_(farthest_in_block_.size(), 1) {
    for (size_t p = 0; p < vertices.size(); ++p) block_of_[static_cast<size_t>(vertices[p])] = static_cast<int>(p / kBlock);
    for (size_t b = 0; b < stale_.size(); ++b) stale_blocks_.push_back(static_cast<int>(b));
  }

  void changed(int vertex) {
    const int b = block_of_[static_cast<size_t>(vertex)];
    if (b >= 0) mark_stale(static_cast<size_t>(b));
  }
  void all_changed() {
    for (size_t b = 0; b < stale_.size(); ++b) mark_stale(b);
  }

  int farthest() {
    for (int b : stale_blocks_) rescan(static_cast<size_t>(b));
    stale_blocks_.clear();
    int best = farthest_in_block_.front();
    for (int candidate : farthest_in_block_)
      if (distance_[static_cast<size_t>(candidate)] > distance_[static_cast<size_t>(best)]) best = candidate;
    return best;
  }

 private:
  static constexpr size_t kBlock = 1024;

  void mark_stale(size_t b) {
    if (stale_[b]) return;
    stale_[b] = 1;
    stale_blocks_.push_back(static_cast<int>(b));
  }

  void rescan(size_t b) {
    const size_t end = std::min(vertices_.size(), (b + 1) * kBlock);
    int best = vertices_[b * kBlock];
    for (size_t p = b * kBlock; p < end; ++p)
      if (distance_[static_cast<size_t>(vertices_[p])] > distance_[static_cast<size_t>(best)]) best = vertices_[p];
    farthest_in_block_[b] = best;
    stale_[b] = 0;
  }

  const std::vector<int>& vertices_;
  const std::vector<double>& distance_;
  std::vector<int> block_of_;           // per graph vertex, -1 outside the list
  std::vector<int> farthest_in_block_;  // a vertex id per block
  std::vector<char> stale_;
  std::vector<int> stale_blocks_;
};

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
  FarthestInList farthest_vertex(vertices, distance);
  // Grows the sites' cells from `source` (site `site`): a vertex changes cell when it is nearer.
  auto grow = [&](int source, int site) {
    MinQueue queue;
    distance[static_cast<size_t>(source)] = 0.0;
    site_of[static_cast<size_t>(source)] = site;
    farthest_vertex.changed(source);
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
          farthest_vertex.changed(w);
          queue.push({nd, w});
        }
      }
    }
  };
  Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
  for (int v : vertices) centroid += V.row(v);
  centroid /= static_cast<double>(vertices.size());
  int start = vertices.front();
  for (int v : vertices)
    if ((V.row(v) - centroid).squaredNorm() < (V.row(start) - centroid).squaredNorm()) start = v;
  grow(start, 0);
  const int first = farthest_vertex.farthest();
  std::fill(distance.begin(), distance.end(), kUnreached);
  std::fill(site_of.begin(), site_of.end(), -1);
  farthest_vertex.all_changed();

  std::vector<int> sites;
  sites.reserve(static_cast<size_t>(count));
  for (int next = first; static_cast<int>(sites.size()) < count; next = farthest_vertex.farthest()) {
    // Vertices no site reaches yet (another part) are infinitely far, so every part gets a site
    // before any part gets a second.
    grow(next, static_cast<int>(sites.size()));
    sites.push_back(next);
  }
  return sites;
}

}  // namespace demea
