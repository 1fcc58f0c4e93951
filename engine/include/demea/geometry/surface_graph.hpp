#pragma once
// Distances along a mesh's edges (Dijkstra over the edge graph): the surface-aware measure that
// node sampling and skinning use, so that two fingers close in space are far apart on the hand.
#include <functional>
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

// Dijkstra from `source` over the vertices within `radius` (inclusive) along the edges; calls
// visit(vertex, distance) once per vertex reached, in increasing distance, the source first.
void visit_within(const SurfaceGraph& graph, int source, double radius,
                  const std::function<void(int, double)>& visit);

// Multi-source Dijkstra: per vertex the distance along the edges to its nearest source and that
// source's index in `sources` (infinity and -1 where none is reached, e.g. another part).
struct NearestSources {
  std::vector<double> distance;
  std::vector<int> source_of;
};
NearestSources nearest_sources(const SurfaceGraph& graph, const std::vector<int>& sources);

// Farthest-point sampling by surface distance over `vertices` (one part or several): the first
// site is the vertex farthest from the one nearest their centroid, every next site the vertex
// farthest along the surface from all sites so far, where a vertex no site reaches counts as
// infinitely far (ties: the earlier in `vertices`). Incremental Dijkstra, so each site only re-walks its own Voronoi cell.
// Returns `count` distinct vertex ids (count <= vertices.size()); `site_of[v]` (resized to the
// graph's vertex count, -1 outside `vertices`) receives the index of v's nearest site, so that
// sites whose cells share a mesh edge are neighbours. Throws demea::Error for count < 1.
std::vector<int> farthest_point_sites(const SurfaceGraph& graph, const Vertices& V, const std::vector<int>& vertices,
                                      int count, std::vector<int>& site_of);

}  // namespace demea
