#include "demea/geometry/mesh_topology.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <numeric>
#include <utility>

#include "demea/io/mesh_io.hpp"

namespace demea {
namespace {

int find_root(std::vector<int>& parent, int v) {
  while (parent[static_cast<size_t>(v)] != v) {
    parent[static_cast<size_t>(v)] = parent[static_cast<size_t>(parent[static_cast<size_t>(v)])];
    v = parent[static_cast<size_t>(v)];
  }
  return v;
}

// Counts of edges by the number of faces on them: {boundary (1), non-manifold (>= 3)}.
std::pair<int, int> edge_face_counts(const Faces& F) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(static_cast<size_t>(F.rows()) * 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = F(f, c), b = F(f, (c + 1) % 3);
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  int boundary = 0, nonmanifold = 0;
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i == 1) ++boundary;
    if (j - i >= 3) ++nonmanifold;
    i = j;
  }
  return {boundary, nonmanifold};
}

}  // namespace

MeshParts connected_parts(const Faces& F, int num_vertices) {
  std::vector<int> parent(static_cast<size_t>(num_vertices));
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> in_face(static_cast<size_t>(num_vertices), 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int c = 0; c < 3; ++c) in_face[static_cast<size_t>(F(f, c))] = 1;
    for (int c = 1; c < 3; ++c) {
      const int a = find_root(parent, F(f, 0)), b = find_root(parent, F(f, c));
      if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
    }
  }
  MeshParts parts;
  parts.part_of = Eigen::VectorXi::Constant(num_vertices, -1);
  std::vector<int> part_of_root(static_cast<size_t>(num_vertices), -1);
  for (int v = 0; v < num_vertices; ++v) {
    if (!in_face[static_cast<size_t>(v)]) continue;
    int& part = part_of_root[static_cast<size_t>(find_root(parent, v))];
    if (part < 0) {
      part = parts.count++;
      parts.vertices.push_back(0);
    }
    parts.part_of[v] = part;
    ++parts.vertices[static_cast<size_t>(part)];
  }
  return parts;
}

int MeshTopology::surface_vertices() const {
  int count = 0;
  for (Eigen::Index v = 0; v < representative.size(); ++v)
    count += (representative[v] == v && parts.part_of[v] >= 0) ? 1 : 0;
  return count;
}

nlohmann::json MeshTopology::report() const {
  return {{"parts", parts.count},
          {"surface_vertices", surface_vertices()},
          {"boundary_edges", boundary_edges},
          {"nonmanifold_edges", nonmanifold_edges},
          {"welded_vertices", welded_vertices},
          {"unreferenced_vertices", unreferenced_vertices},
          {"removed_faces", removed_faces}};
}

MeshTopology mesh_topology(const TriMesh& mesh, double weld_tolerance) {
  const int n = mesh.num_vertices();
  MeshTopology topology;
  const double diagonal = n > 0 ? (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm() : 0.0;
  Eigen::VectorXi welded_index;
  weld_vertices(TriMesh{mesh.V, Faces(0, 3)}, weld_tolerance * diagonal, &welded_index);
  // weld_vertices numbers merged vertices in order of first appearance: the first one stands for all.
  std::vector<int> first_of(static_cast<size_t>(n), -1);
  topology.representative.resize(n);
  for (int v = 0; v < n; ++v) {
    int& first = first_of[static_cast<size_t>(welded_index[v])];
    if (first < 0) first = v;
    topology.representative[v] = first;
    topology.welded_vertices += first != v ? 1 : 0;
  }

  std::vector<std::array<int, 3>> seen;  // sorted corner triples of the faces kept so far
  std::vector<Eigen::RowVector3i> kept;
  seen.reserve(static_cast<size_t>(mesh.num_faces()));
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::RowVector3i t(topology.representative[mesh.F(f, 0)], topology.representative[mesh.F(f, 1)],
                               topology.representative[mesh.F(f, 2)]);
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) continue;
    std::array<int, 3> key = {t[0], t[1], t[2]};
    std::sort(key.begin(), key.end());
    seen.push_back(key);
    kept.push_back(t);
  }
  // Keep the first of each repeated triple, in face order.
  std::vector<size_t> order(seen.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return seen[a] < seen[b]; });
  std::vector<char> keep(seen.size(), 1);
  for (size_t i = 1; i < order.size(); ++i)
    if (seen[order[i]] == seen[order[i - 1]]) keep[order[i]] = 0;
  topology.faces.resize(std::count(keep.begin(), keep.end(), char{1}), 3);
  Eigen::Index row = 0;
  for (size_t f = 0; f < kept.size(); ++f)
    if (keep[f]) topology.faces.row(row++) = kept[f];
  topology.removed_faces = mesh.num_faces() - static_cast<int>(topology.faces.rows());

  topology.parts = connected_parts(topology.faces, n);
  for (int v = 0; v < n; ++v) {
    if (topology.is_duplicate(v))
      topology.parts.part_of[v] = topology.parts.part_of[topology.representative[v]];
    else if (topology.parts.part_of[v] < 0)
      ++topology.unreferenced_vertices;
  }
  std::tie(topology.boundary_edges, topology.nonmanifold_edges) = edge_face_counts(topology.faces);
  return topology;
}

std::vector<double> part_areas(const Vertices& V, const Faces& F, const MeshParts& parts) {
  std::vector<double> areas(static_cast<size_t>(parts.count), 0.0);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    areas[static_cast<size_t>(parts.part_of[F(f, 0)])] += 0.5 * (b - a).cross(c - a).norm();
  }
  return areas;
}

}  // namespace demea
