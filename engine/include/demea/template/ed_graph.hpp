#pragma once
// The embedded deformation graph (supplement S.8).
#include <string>
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea {

// How the graph's nodes are placed. Even: farthest-point samples along the surface, over all parts
// at once, so every region is covered whatever its curvature or shape; the paper's quadric
// Decimation leaves flat and evenly curved regions (where every collapse costs the same) to tie
// breaks and can empty half a sheet. Grid: the regular sub-grid of a rows x cols sheet (the paper's
// hand-made cloth graph), chosen by the template for a mesh that is such a grid.
enum class NodePlacement { Even, Decimation, Grid };
const char* node_placement_name(NodePlacement placement);  // "even", "decimation", "grid"
NodePlacement parse_node_placement(const std::string& text);  // throws demea::Error naming the choices

struct EDGraph {
  // node_vertex[l] = mesh vertex index of node l, sorted increasingly (so node l is vertex l of
  // the hierarchy level that holds the graph).
  Eigen::VectorXi node_vertex;
  // Canonical node positions g_l (= template positions of node_vertex).
  Vertices positions;
  // Undirected graph edges (l < m) between node indices, from the decimated mesh's connectivity.
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> edges;

  int num_nodes() const { return static_cast<int>(node_vertex.size()); }
};

// Full-edge-collapse quadric decimation with optimal vertex placement (positions move, as in
// MeshLab's filter) and a penalty on face flips and slivers, down to `target_vertices`.
// Deterministic. Returns the decimated mesh (vertices renumbered).
TriMesh decimate_quadric(const TriMesh& mesh, int target_vertices);

// Places `node_count` nodes over the connected parts in proportion to their surface area (every
// part gets at least one, so a mesh of more parts than nodes gets one node per part). Each part is
// decimated to its count, then each decimated vertex, in order, takes its closest vertex of that
// part not yet taken (greedy unique assignment, supplement S.8); a part the decimation cannot bring
// to its count gets farthest-point samples instead. Edges come from the decimated meshes; on a mesh
// of several parts each node is also linked to its 4 nearest nodes (Sumner et al. 2007) and any
// components still apart are joined through their closest node pair, so an eye or a shirt follows
// the body. Vertices in no face never become nodes. Throws demea::Error if node_count is < 4 or
// more than the vertices in faces.
EDGraph build_ed_graph(const TriMesh& mesh, int node_count, NodePlacement placement = NodePlacement::Decimation);

// Even placement (NodePlacement::Even): farthest-point samples along the surface over all parts
// at once (every part gets a node first, then each node goes to the vertex farthest from all
// nodes), so the coverage radius is about even over parts of any shape; edges join nodes whose
// surface Voronoi cells share a mesh edge, plus the nearest-node links between parts.
// Deterministic. Throws demea::Error as build_ed_graph does.
EDGraph build_even_ed_graph(const TriMesh& mesh, int node_count);

// How evenly the nodes cover the mesh: `farthest` is the largest distance from a surface vertex
// (in a face of `mesh`) to its nearest node, in units of `spacing`, the median over nodes of the
// distance to the nearest other node of the same part; `beyond` is the share of surface vertices
// farther than `poor` spacings from every node. Distances run along the mesh's edges, as the
// placement and the default skinning measure them: the two faces of a thin wall, or two touching
// parts, are far apart there however close in space (in space, CAD assemblies of many touching
// parts read 4 spacings where they are within 0.7 along the surface). A vertex that no node
// reaches along the surface counts its straight-line distance, as its skinning row does; a node
// alone on its part has no spacing, and if every node is, spacings are straight lines too.
// A graph is poor when farthest > poor.
struct GraphCoverage {
  double farthest = 0, spacing = 0, beyond = 0;
  int farthest_vertex = -1;
  static constexpr double poor = 2.5;
  bool is_poor() const { return farthest > poor; }
};
GraphCoverage graph_coverage(const TriMesh& mesh, const EDGraph& graph);

}  // namespace demea
