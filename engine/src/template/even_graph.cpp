// Even node placement and the coverage measure (demea/template/ed_graph.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "demea/template/ed_graph.hpp"
#include "demea/core/error.hpp"
#include "demea/geometry/mesh_topology.hpp"
#include "demea/geometry/point_grid.hpp"
#include "demea/geometry/skinning.hpp"
#include "demea/geometry/surface_graph.hpp"
#include "template/graph_sites.hpp"

namespace demea {

EDGraph build_even_ed_graph(const TriMesh& mesh, int node_count) {
  const MeshParts parts = detail::parts_for_nodes(mesh, node_count);
  // One farthest-point sampling over every part at once: a part no node reaches yet is infinitely
  // far, so each part gets its first node before any gets a second, and then each node goes where
  // the coverage is worst. Shares by area (the paper's rule) left long thin parts, such as rods
  // of a CAD model, with vertices 10 node spacings from every node.
  std::vector<int> surface_vertices;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (parts.part_of[v] >= 0) surface_vertices.push_back(v);
  const SurfaceGraph edges_of_mesh = surface_graph(mesh.V, mesh.F);
  std::vector<int> cell_of;
  const std::vector<int> vertex_of_site =
      farthest_point_sites(edges_of_mesh, mesh.V, surface_vertices, std::max(node_count, parts.count), cell_of);
  // Nodes whose surface Voronoi cells touch are neighbours: the dual of the cells, as the
  // decimated mesh's edges are for the paper's placement.
  std::vector<std::pair<int, int>> site_edges;
  const auto mesh_edges = unique_edges(mesh.F);
  for (Eigen::Index e = 0; e < mesh_edges.rows(); ++e) {
    const int a = cell_of[static_cast<size_t>(mesh_edges(e, 0))], b = cell_of[static_cast<size_t>(mesh_edges(e, 1))];
    if (a != b && a >= 0 && b >= 0) site_edges.emplace_back(std::min(a, b), std::max(a, b));
  }
  return detail::graph_from_sites(mesh, vertex_of_site, site_edges, parts.count > 1);
}

namespace {

// Median over nodes of the distance to the nearest other node along the surface: the lightest
// path through the boundary of the node's cell (exact: the shortest path to the nearest other node
// leaves the cell through such an edge). Nodes alone on their part are left out; 0 when all are.
double median_surface_spacing(const SurfaceGraph& edges_of_mesh, const NearestSources& nearest, int nodes) {
  std::vector<double> nearest_other(static_cast<size_t>(nodes), std::numeric_limits<double>::infinity());
  for (int v = 0; v < edges_of_mesh.num_vertices(); ++v) {
    const int a = nearest.source_of[static_cast<size_t>(v)];
    if (a < 0) continue;
    for (int k = edges_of_mesh.offsets[static_cast<size_t>(v)]; k < edges_of_mesh.offsets[static_cast<size_t>(v) + 1]; ++k) {
      const auto w = static_cast<size_t>(edges_of_mesh.neighbours[static_cast<size_t>(k)]);
      const int b = nearest.source_of[w];
      if (b < 0 || b == a) continue;
      const double path = nearest.distance[static_cast<size_t>(v)] + edges_of_mesh.lengths[static_cast<size_t>(k)] + nearest.distance[w];
      nearest_other[static_cast<size_t>(a)] = std::min(nearest_other[static_cast<size_t>(a)], path);
    }
  }
  std::vector<double> finite;
  for (double d : nearest_other)
    if (std::isfinite(d)) finite.push_back(d);
  if (finite.empty()) return 0.0;
  std::nth_element(finite.begin(), finite.begin() + static_cast<std::ptrdiff_t>(finite.size() / 2), finite.end());
  return finite[finite.size() / 2];
}

}  // namespace

GraphCoverage graph_coverage(const TriMesh& mesh, const EDGraph& graph) {
  GraphCoverage coverage;
  const int nodes = graph.num_nodes();
  if (nodes < 2) return coverage;
  const SurfaceGraph edges_of_mesh = surface_graph(mesh.V, mesh.F);
  const NearestSources nearest =
      nearest_sources(edges_of_mesh, std::vector<int>(graph.node_vertex.data(), graph.node_vertex.data() + nodes));
  coverage.spacing = median_surface_spacing(edges_of_mesh, nearest, nodes);
  if (!(coverage.spacing > 0)) coverage.spacing = median_node_spacing(graph.positions);
  if (!(coverage.spacing > 0)) return coverage;
  const PointGrid node_grid(graph.positions);
  std::vector<char> in_face(static_cast<size_t>(mesh.num_vertices()), 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) in_face[static_cast<size_t>(mesh.F(f, k))] = 1;
  long long surface = 0, beyond = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (!in_face[static_cast<size_t>(v)]) continue;
    double distance = nearest.distance[static_cast<size_t>(v)];
    if (!std::isfinite(distance)) node_grid.nearest(mesh.V.row(v).transpose(), &distance);
    const double spacings = distance / coverage.spacing;
    ++surface;
    if (spacings > GraphCoverage::poor) ++beyond;
    if (spacings > coverage.farthest) {
      coverage.farthest = spacings;
      coverage.farthest_vertex = v;
    }
  }
  coverage.beyond = surface > 0 ? static_cast<double>(beyond) / static_cast<double>(surface) : 0.0;
  return coverage;
}

}  // namespace demea
