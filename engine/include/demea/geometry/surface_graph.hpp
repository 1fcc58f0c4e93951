#pragma once
// Distances along a mesh's edges (Dijkstra over the edge graph): the surface-aware measure that
// node sampling and skinning use, so that two fingers close in space are far apart on the hand.
#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea {

// The mesh's edges as adjacency lists (compressed rows), each edge with its Euclidean length.
// Vertices in no face have no neighbours.
struct SurfaceGraph {
  std::vector<int> offsets;     // neighbours of v: neighbours[offsets[v] .. offsets[v + 1])
  std::vector<int> neighbours;
  std::vector<double> lengths;  // the length of each entry of neighbours

  int num_vertices() const { return static_cast<int>(offsets.size()) - 1; }
};
SurfaceGraph surface_graph(const Vertices& V, const Faces& F);

// Dijkstra walks from one source at a time over the vertices within a radius (inclusive) along
// the edges, for many sources on one graph: the bookkeeping is dense and kept between walks, so a
// walk costs what it reaches, not the mesh's size (hashed bookkeeping made the surface skinning
// of a million-vertex scan a third of its template time). `graph` must outlive the walker.
class SurfaceWalker {
 public:
  explicit SurfaceWalker(const SurfaceGraph& graph)
      : graph_(graph),
        best_(static_cast<size_t>(graph.num_vertices()), std::numeric_limits<double>::infinity()),
        settled_(static_cast<size_t>(graph.num_vertices()), 0) {}

  // Calls visit(vertex, distance) once per vertex within `radius` of `source`, in increasing
  // distance (ties: the lower vertex id), the source first. visit returns whether the walk goes on
  // through the vertex: after false, the vertices beyond are reached only along paths that avoid
  // it, so each gets the distance of its shortest such path, or no visit.
  template <class Visit>
  void walk(int source, double radius, Visit&& visit) {
    best_[static_cast<size_t>(source)] = 0.0;
    touched_.push_back(source);
    queue_.push({0.0, source});
    while (!queue_.empty()) {
      const auto [d, v] = queue_.top();
      queue_.pop();
      if (settled_[static_cast<size_t>(v)]) continue;
      settled_[static_cast<size_t>(v)] = 1;
      if (!visit(v, d)) continue;
      for (int k = graph_.offsets[static_cast<size_t>(v)]; k < graph_.offsets[static_cast<size_t>(v) + 1]; ++k) {
        const int w = graph_.neighbours[static_cast<size_t>(k)];
        const double nd = d + graph_.lengths[static_cast<size_t>(k)];
        double& best = best_[static_cast<size_t>(w)];
        if (nd > radius || best <= nd) continue;
        if (best == std::numeric_limits<double>::infinity()) touched_.push_back(w);
        best = nd;
        queue_.push({nd, w});
      }
    }
    for (int t : touched_) best_[static_cast<size_t>(t)] = std::numeric_limits<double>::infinity(), settled_[static_cast<size_t>(t)] = 0;
    touched_.clear();
  }

 private:
  using Entry = std::pair<double, int>;  // (distance, vertex)
  const SurfaceGraph& graph_;
  std::vector<double> best_;
  std::vector<char> settled_;
  std::vector<int> touched_;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue_;
};

// Multi-source Dijkstra: per vertex the distance along the edges to its nearest source and that
// source's index in `sources` (infinity and -1 where none is reached, e.g. another part).
struct NearestSources {
  std::vector<double> distance;
  std::vector<int> source_of;
};
NearestSources nearest_sources(const SurfaceGraph& graph, const std::vector<int>& sources);

// Farthest-point sampling by surface distance over `vertices` (distinct ids; one part or
// several): the first site is the vertex farthest from the one nearest their centroid, every next
// site the vertex farthest along the surface from all sites so far, where a vertex no site reaches
// counts as infinitely far (ties: the earlier in `vertices`). Incremental Dijkstra, so each site
// only re-walks its own Voronoi cell, and only the blocks of `vertices` that cell touches are
// searched again for the next site.
// Returns `count` distinct vertex ids (count <= vertices.size()); `site_of[v]` (resized to the
// graph's vertex count, -1 outside `vertices`) receives the index of v's nearest site, so that
// sites whose cells share a mesh edge are neighbours. Throws demea::Error for count < 1.
std::vector<int> farthest_point_sites(const SurfaceGraph& graph, const Vertices& V, const std::vector<int>& vertices,
                                      int count, std::vector<int>& site_of);

}  // namespace demea
