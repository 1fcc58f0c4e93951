#pragma once
// Shared by the graph placements (engine/src/template/ed_graph.cpp, even_graph.cpp).
#include <utility>
#include <vector>

#include "demea/template/ed_graph.hpp"
#include "demea/geometry/mesh_topology.hpp"

namespace demea::detail {

// The mesh's connected parts, after checking that `node_count` is in 4..(vertices in faces);
// throws demea::Error otherwise.
MeshParts parts_for_nodes(const TriMesh& mesh, int node_count);

// Adds each node's nearest nodes (any part), then joins components that are still apart through
// their closest node pairs (Kruskal over all pairs), so every part is linked to its neighbours.
void link_nearest_nodes(const Vertices& positions, std::vector<std::pair<int, int>>& edges);

// The graph whose node l is the l-th smallest of `vertex_of_site` (mesh vertex per site), with
// the site edges renumbered accordingly (self-loops dropped, duplicates merged) and, with
// `link_nearest`, the nearest-node links added.
EDGraph graph_from_sites(const TriMesh& mesh, const std::vector<int>& vertex_of_site,
                         const std::vector<std::pair<int, int>>& site_edges, bool link_nearest);

}  // namespace demea::detail
