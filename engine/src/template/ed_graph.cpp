#include "demea/template/ed_graph.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "geometry/collapse_mesh.hpp"
#include "geometry/collapse_queue.hpp"
#include "geometry/quadric.hpp"
#include "template/graph_sites.hpp"
#include "demea/core/error.hpp"
#include "demea/geometry/apportion.hpp"
#include "demea/geometry/mesh_topology.hpp"

namespace demea {
namespace {

using detail::CollapseCandidate;
using detail::CollapseMesh;
using detail::CollapseQueue;
using detail::Quadric;

// MeshLab's quality threshold: new triangles below it make a collapse more expensive (priority =
// error / quality, as in VCG's TriEdgeCollapseQuadric) and, at the strictest level, are refused.
constexpr double kQualityThreshold = 0.3;
// Checks applied per strictness level; the decimation relaxes one level whenever no allowed
// collapse is left, so the requested vertex count is always reached.
enum Strictness : int {
  kQualityAndNormals = 0,   // no flip past 90 degrees, new triangles >= min(0.3, worst before)
  kLooseQuality = 1,        // no flip, new triangles >= min(0.05, worst before)
  kNormalsOnly = 2,         // no flip, no degenerate triangle
  kTopologyOnly = 3,        // link condition only
  kUnchecked = 4,           // anything, as a last resort
};
constexpr std::array<double, 3> kQualityFloor = {kQualityThreshold, 0.05, 0.0};

// 1 for an equilateral triangle, 0 for a degenerate one.
double triangle_quality(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double squared_sides = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  if (squared_sides == 0.0) return 0.0;
  return 2.0 * std::sqrt(3.0) * (b - a).cross(c - a).norm() / squared_sides;
}

class QuadricDecimation {
 public:
  explicit QuadricDecimation(const TriMesh& mesh)
      : positions_(mesh.V),
        topology_(mesh),
        quadrics_(detail::vertex_quadrics(mesh.V, topology_, detail::PlaneWeight::area)),
        queue_(mesh.num_vertices()) {
    const double diagonal = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
    error_floor_ = 1e-12 * std::pow(std::max(diagonal, 1e-300), 4);
  }

  TriMesh run(int target) {
    for (int v = 0; v < topology_.num_vertices(); ++v)
      for (int w : topology_.neighbors(v))
        if (w > v) push(v, w);
    while (topology_.num_alive_vertices() > target) {
      CollapseCandidate next;
      if (!queue_.pop(next)) {
        relax_or_throw(target);
        continue;
      }
      CollapseCandidate current;
      if (!evaluate(next.a, next.b, current)) {
        queue_.block(next.a, next.b);
        continue;
      }
      // Neighbours moved since this entry was queued and made it worse: requeue it.
      if (current.priority > next.priority) {
        queue_.push(current);
        continue;
      }
      collapse(current);
    }
    Eigen::VectorXi kept;
    return topology_.compact(positions_, kept);
  }

 private:
  Eigen::Vector3d position(int v) const { return positions_.row(v).transpose(); }

  // Lowest-error position: the quadric's minimiser when its 3x3 system is well conditioned and
  // the minimiser lies near the edge, else the best of the endpoints and the midpoint.
  Eigen::Vector3d placement(const Quadric& q, int a, int b) const {
    const Eigen::Vector3d pa = position(a), pb = position(b), middle = 0.5 * (pa + pb);
    std::vector<Eigen::Vector3d> candidates;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
    eigen.computeDirect(q.A);
    const Eigen::Vector3d lambda = eigen.eigenvalues();
    if (lambda[2] > 0.0 && lambda[0] > 1e-6 * lambda[2]) {
      const Eigen::Matrix3d& U = eigen.eigenvectors();
      const Eigen::Vector3d optimum = U * (U.transpose() * -q.b).cwiseQuotient(lambda);
      if ((optimum - middle).norm() <= (pb - pa).norm()) candidates.push_back(optimum);
    }
    candidates.insert(candidates.end(), {pa, pb, middle});
    Eigen::Vector3d best = candidates.front();
    double best_error = q(best);
    for (const Eigen::Vector3d& x : candidates) {
      const double error = q(x);
      if (error < best_error) {
        best_error = error;
        best = x;
      }
    }
    return best;
  }

  // Fills the candidate for collapsing (a, b) into the lower index; false if the current
  // strictness forbids it.
  bool evaluate(int a, int b, CollapseCandidate& out) const {
    if (strictness_ < kUnchecked && !topology_.link_condition(a, b)) return false;
    const Quadric merged = quadrics_[static_cast<size_t>(a)] + quadrics_[static_cast<size_t>(b)];
    const Eigen::Vector3d x = placement(merged, a, b);

    double worst_before = 1.0, worst_after = 1.0;
    bool flips = false;
    for (int v : {a, b}) {
      for (int f : topology_.faces_of(v)) {
        const std::array<int, 3>& tri = topology_.face(f);
        std::array<Eigen::Vector3d, 3> before, after;
        bool on_edge = false;
        for (size_t k = 0; k < 3; ++k) {
          before[k] = position(tri[k]);
          const bool moves = tri[k] == a || tri[k] == b;
          after[k] = moves ? x : before[k];
          on_edge = on_edge || (tri[k] == (v == a ? b : a));
        }
        worst_before = std::min(worst_before, triangle_quality(before[0], before[1], before[2]));
        if (on_edge) continue;  // this face disappears
        worst_after = std::min(worst_after, triangle_quality(after[0], after[1], after[2]));
        const Eigen::Vector3d normal_before = (before[1] - before[0]).cross(before[2] - before[0]);
        const Eigen::Vector3d normal_after = (after[1] - after[0]).cross(after[2] - after[0]);
        flips = flips || normal_before.dot(normal_after) < 0.0;
      }
    }
    if (strictness_ <= kNormalsOnly) {
      if (flips) return false;
      const double floor = kQualityFloor[static_cast<size_t>(strictness_)];
      if (worst_after < std::min(floor, worst_before) || worst_after == 0.0) return false;
    }

    out.a = a;
    out.b = b;
    out.kept = a;
    out.position = x;
    const double quality_weight = std::clamp(worst_after, 1e-3, kQualityThreshold);
    out.priority = std::max(merged(x), error_floor_) / quality_weight;
    return true;
  }

  void push(int a, int b) {
    CollapseCandidate candidate;
    if (evaluate(a, b, candidate))
      queue_.push(candidate);
    else
      queue_.block(a, b);
  }

  void collapse(const CollapseCandidate& c) {
    const int kept = c.a, removed = c.b;
    topology_.collapse(removed, kept);
    positions_.row(kept) = c.position.transpose();
    quadrics_[static_cast<size_t>(kept)] += quadrics_[static_cast<size_t>(removed)];
    queue_.touch(kept);
    queue_.touch(removed);

    const std::vector<int> around_kept = topology_.neighbors(kept);
    // Edges parked on the moved vertex's 1-ring may be allowed now.
    std::vector<int> released_at{kept, removed};
    released_at.insert(released_at.end(), around_kept.begin(), around_kept.end());
    requeue_after_collapse(queue_, topology_, kept, released_at, around_kept,
                           [this](int a, int b) { push(a, b); });
  }

  void relax_or_throw(int target) {
    if (strictness_ < kUnchecked && queue_.has_blocked()) {
      ++strictness_;
      for (const CollapseQueue::Edge& e : queue_.release_all())
        if (topology_.alive(e.first) && topology_.alive(e.second)) push(e.first, e.second);
      return;
    }
    throw Error("decimate_quadric", "cannot reduce the mesh to " + std::to_string(target) +
                                        " vertices: stuck at " +
                                        std::to_string(topology_.num_alive_vertices()) +
                                        " with no edge left to collapse");
  }

  Vertices positions_;
  CollapseMesh topology_;
  std::vector<Quadric> quadrics_;
  CollapseQueue queue_;
  double error_floor_ = 0.0;
  int strictness_ = kQualityAndNormals;
};

}  // namespace

TriMesh decimate_quadric(const TriMesh& mesh, int target_vertices) {
  validate_mesh(mesh, "decimate_quadric");
  if (target_vertices < 1 || target_vertices > mesh.num_vertices())
    throw Error("decimate_quadric", "target of " + std::to_string(target_vertices) +
                                        " vertices is not in 1.." + std::to_string(mesh.num_vertices()));
  return QuadricDecimation(mesh).run(target_vertices);
}

namespace {

// Sumner et al. 2007 link each node to its k nearest nodes; 4 is their smallest k.
constexpr int kNearestNodeLinks = 4;

using Edge = std::pair<int, int>;

// One part as a mesh of its own: its vertices (mesh ids in `ids`, increasing) and faces.
TriMesh part_mesh(const TriMesh& mesh, const MeshParts& parts, int part, std::vector<int>& ids) {
  ids.clear();
  std::vector<int> local(static_cast<size_t>(mesh.num_vertices()), -1);
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (parts.part_of[v] == part) {
      local[static_cast<size_t>(v)] = static_cast<int>(ids.size());
      ids.push_back(v);
    }
  TriMesh sub;
  sub.V.resize(static_cast<Eigen::Index>(ids.size()), 3);
  for (size_t i = 0; i < ids.size(); ++i) sub.V.row(static_cast<Eigen::Index>(i)) = mesh.V.row(ids[i]);
  std::vector<Eigen::RowVector3i> faces;
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (parts.part_of[mesh.F(f, 0)] == part)
      faces.emplace_back(local[static_cast<size_t>(mesh.F(f, 0))], local[static_cast<size_t>(mesh.F(f, 1))],
                         local[static_cast<size_t>(mesh.F(f, 2))]);
  sub.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) sub.F.row(static_cast<Eigen::Index>(f)) = faces[f];
  return sub;
}

// Farthest-point samples, from the vertex nearest the centroid: node sites for a part too small
// or too broken for the decimation to reach its count.
Vertices farthest_points(const Vertices& V, int count) {
  const Eigen::RowVector3d centroid = V.colwise().mean();
  std::vector<double> distance(static_cast<size_t>(V.rows()), std::numeric_limits<double>::infinity());
  int next = 0;
  for (Eigen::Index v = 1; v < V.rows(); ++v)
    if ((V.row(v) - centroid).squaredNorm() < (V.row(next) - centroid).squaredNorm()) next = static_cast<int>(v);
  Vertices sites(count, 3);
  for (int s = 0; s < count; ++s) {
    sites.row(s) = V.row(next);
    int farthest = 0;
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      distance[static_cast<size_t>(v)] = std::min(distance[static_cast<size_t>(v)], (V.row(v) - V.row(next)).squaredNorm());
      if (distance[static_cast<size_t>(v)] > distance[static_cast<size_t>(farthest)]) farthest = static_cast<int>(v);
    }
    next = farthest;
  }
  return sites;
}

// Greedy unique assignment (supplement S.8): each site in turn takes its closest vertex that no
// earlier site took; ties go to the lower vertex index. Returns indices into V.
std::vector<int> assign_sites(const Vertices& V, const Vertices& sites) {
  std::vector<char> taken(static_cast<size_t>(V.rows()), 0);
  std::vector<int> chosen(static_cast<size_t>(sites.rows()));
  for (Eigen::Index s = 0; s < sites.rows(); ++s) {
    int best = -1;
    double best_distance = std::numeric_limits<double>::infinity();
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      if (taken[static_cast<size_t>(v)]) continue;
      const double d = (V.row(v) - sites.row(s)).squaredNorm();
      if (d < best_distance) {
        best_distance = d;
        best = static_cast<int>(v);
      }
    }
    taken[static_cast<size_t>(best)] = 1;
    chosen[static_cast<size_t>(s)] = best;
  }
  return chosen;
}

}  // namespace

namespace detail {

MeshParts parts_for_nodes(const TriMesh& mesh, int node_count) {
  validate_mesh(mesh, "build_ed_graph");
  MeshParts parts = connected_parts(mesh.F, mesh.num_vertices());
  const int surface = std::accumulate(parts.vertices.begin(), parts.vertices.end(), 0);
  if (node_count < 4 || node_count > surface)
    throw Error("build_ed_graph", "node count " + std::to_string(node_count) + " is not in 4.." +
                                      std::to_string(surface) + " (the mesh's vertices in faces)");
  return parts;
}

// Adds each node's nearest nodes (any part), then joins components that are still apart through
// their closest node pairs (Kruskal over all pairs), so every part is linked to its neighbours.
void link_nearest_nodes(const Vertices& positions, std::vector<Edge>& edges) {
  const int n = static_cast<int>(positions.rows());
  std::vector<std::pair<double, Edge>> pairs;
  pairs.reserve(static_cast<size_t>(n) * static_cast<size_t>(std::max(0, n - 1)) / 2);
  for (int l = 0; l < n; ++l)
    for (int m = l + 1; m < n; ++m) pairs.push_back({(positions.row(l) - positions.row(m)).squaredNorm(), {l, m}});
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> links(static_cast<size_t>(n), 0);
  for (const auto& [d, e] : pairs) {
    (void)d;
    if (links[static_cast<size_t>(e.first)] < kNearestNodeLinks || links[static_cast<size_t>(e.second)] < kNearestNodeLinks) {
      edges.push_back(e);
      ++links[static_cast<size_t>(e.first)];
      ++links[static_cast<size_t>(e.second)];
    }
  }
  std::vector<int> parent(static_cast<size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int v) {
    while (parent[static_cast<size_t>(v)] != v) v = parent[static_cast<size_t>(v)] = parent[static_cast<size_t>(parent[static_cast<size_t>(v)])];
    return v;
  };
  for (const Edge& e : edges) parent[static_cast<size_t>(root(e.first))] = root(e.second);
  for (const auto& [d, e] : pairs) {
    (void)d;
    if (root(e.first) == root(e.second)) continue;
    parent[static_cast<size_t>(root(e.first))] = root(e.second);
    edges.push_back(e);
  }
}


EDGraph graph_from_sites(const TriMesh& mesh, const std::vector<int>& vertex_of_site,
                         const std::vector<std::pair<int, int>>& site_edges, bool link_nearest) {
  const int nodes = static_cast<int>(vertex_of_site.size());
  std::vector<int> order(static_cast<size_t>(nodes));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int l, int m) {
    return vertex_of_site[static_cast<size_t>(l)] < vertex_of_site[static_cast<size_t>(m)];
  });
  std::vector<int> rank(static_cast<size_t>(nodes));
  EDGraph graph;
  graph.node_vertex.resize(nodes);
  graph.positions.resize(nodes, 3);
  for (int l = 0; l < nodes; ++l) {
    const int site = order[static_cast<size_t>(l)];
    rank[static_cast<size_t>(site)] = l;
    graph.node_vertex(l) = vertex_of_site[static_cast<size_t>(site)];
    graph.positions.row(l) = mesh.V.row(graph.node_vertex(l));
  }

  std::vector<Edge> edges;
  edges.reserve(site_edges.size());
  for (const Edge& e : site_edges) {
    const int l = rank[static_cast<size_t>(e.first)], m = rank[static_cast<size_t>(e.second)];
    if (l != m) edges.emplace_back(std::min(l, m), std::max(l, m));
  }
  if (link_nearest) link_nearest_nodes(graph.positions, edges);
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  graph.edges.resize(static_cast<Eigen::Index>(edges.size()), 2);
  for (size_t e = 0; e < edges.size(); ++e) {
    graph.edges(static_cast<Eigen::Index>(e), 0) = edges[e].first;
    graph.edges(static_cast<Eigen::Index>(e), 1) = edges[e].second;
  }
  return graph;
}

}  // namespace detail

const char* node_placement_name(NodePlacement placement) {
  switch (placement) {
    case NodePlacement::Even: return "even";
    case NodePlacement::Decimation: return "decimation";
    case NodePlacement::Grid: return "grid";
  }
  return "?";
}

NodePlacement parse_node_placement(const std::string& text) {
  for (NodePlacement p : {NodePlacement::Even, NodePlacement::Decimation, NodePlacement::Grid})
    if (text == node_placement_name(p)) return p;
  throw Error("node placement '" + text + "' is not one of even, decimation, grid");
}

EDGraph build_ed_graph(const TriMesh& mesh, int node_count, NodePlacement placement) {
  if (placement == NodePlacement::Even) return build_even_ed_graph(mesh, node_count);
  if (placement == NodePlacement::Grid)
    throw Error("build_ed_graph", "a grid graph comes from the grid hierarchy (build_template), not from a node count");
  const MeshParts parts = detail::parts_for_nodes(mesh, node_count);
  const std::vector<int> counts = apportion(std::max(node_count, parts.count), part_areas(mesh.V, mesh.F, parts),
                                            std::vector<int>(static_cast<size_t>(parts.count), 1), parts.vertices);

  std::vector<int> vertex_of_site;  // mesh vertex of each node before sorting
  std::vector<Edge> site_edges;
  bool sampled_without_edges = false;
  std::vector<int> ids;
  for (int p = 0; p < parts.count; ++p) {
    const TriMesh sub = part_mesh(mesh, parts, p, ids);
    const int count = counts[static_cast<size_t>(p)];
    TriMesh decimated;
    try {
      decimated = count == sub.num_vertices() ? sub : decimate_quadric(sub, count);
    } catch (const Error&) {
      decimated = TriMesh{farthest_points(sub.V, count), Faces(0, 3)};
      sampled_without_edges = true;
    }
    const int first = static_cast<int>(vertex_of_site.size());
    for (int local : assign_sites(sub.V, decimated.V)) vertex_of_site.push_back(ids[static_cast<size_t>(local)]);
    const auto decimated_edges = unique_edges(decimated.F);
    for (Eigen::Index e = 0; e < decimated_edges.rows(); ++e)
      site_edges.emplace_back(first + decimated_edges(e, 0), first + decimated_edges(e, 1));
  }

  // A single closed part keeps the paper's graph: the decimated mesh's edges alone.
  return detail::graph_from_sites(mesh, vertex_of_site, site_edges, parts.count > 1 || sampled_without_edges);
}

}  // namespace demea
