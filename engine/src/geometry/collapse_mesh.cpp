#include "geometry/collapse_mesh.hpp"

#include <algorithm>
#include <iterator>

namespace demea::detail {
namespace {

bool contains(const std::array<int, 3>& tri, int v) {
  return tri[0] == v || tri[1] == v || tri[2] == v;
}

std::array<int, 3> sorted(std::array<int, 3> tri) {
  std::sort(tri.begin(), tri.end());
  return tri;
}

}  // namespace

CollapseMesh::CollapseMesh(const TriMesh& mesh)
    : vertex_faces_(static_cast<size_t>(mesh.num_vertices())),
      alive_(static_cast<size_t>(mesh.num_vertices()), 1),
      alive_count_(mesh.num_vertices()) {
  faces_.reserve(static_cast<size_t>(mesh.num_faces()));
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const std::array<int, 3> tri = {mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)};
    const bool degenerate = tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0];
    const bool keep = !degenerate && find_duplicate(tri[0], tri) < 0;
    faces_.push_back(tri);
    face_alive_.push_back(keep ? 1 : 0);
    if (!keep) continue;
    for (int v : tri) vertex_faces_[static_cast<size_t>(v)].push_back(f);
  }
}

std::vector<int> CollapseMesh::neighbors(int v) const {
  std::vector<int> result;
  for (int f : faces_of(v))
    for (int w : face(f))
      if (w != v) result.push_back(w);
  std::sort(result.begin(), result.end());
  result.erase(std::unique(result.begin(), result.end()), result.end());
  return result;
}

int CollapseMesh::faces_on_edge(int a, int b) const {
  int count = 0;
  for (int f : faces_of(a)) count += contains(face(f), b) ? 1 : 0;
  return count;
}

bool CollapseMesh::is_boundary_vertex(int v) const {
  // Each face at v holds two edges at v; an edge listed once has one face.
  std::vector<int> edge_ends;
  edge_ends.reserve(2 * faces_of(v).size());
  for (int f : faces_of(v))
    for (int w : face(f))
      if (w != v) edge_ends.push_back(w);
  std::sort(edge_ends.begin(), edge_ends.end());
  for (size_t i = 0; i < edge_ends.size(); ++i) {
    const bool same_as_previous = i > 0 && edge_ends[i - 1] == edge_ends[i];
    const bool same_as_next = i + 1 < edge_ends.size() && edge_ends[i + 1] == edge_ends[i];
    if (!same_as_previous && !same_as_next) return true;
  }
  return false;
}

bool CollapseMesh::has_face(int a, int b, int c) const {
  for (int f : faces_of(a))
    if (contains(face(f), b) && contains(face(f), c)) return true;
  return false;
}

int CollapseMesh::find_duplicate(int v, const std::array<int, 3>& tri) const {
  const std::array<int, 3> key = sorted(tri);
  for (int f : faces_of(v))
    if (sorted(face(f)) == key) return f;
  return -1;
}

bool CollapseMesh::link_condition(int a, int b) const {
  std::vector<int> opposite;
  for (int f : faces_of(a)) {
    const std::array<int, 3>& tri = face(f);
    if (!contains(tri, b)) continue;
    for (int w : tri)
      if (w != a && w != b) opposite.push_back(w);
  }
  if (opposite.empty() || opposite.size() > 2) return false;
  std::sort(opposite.begin(), opposite.end());

  const std::vector<int> around_a = neighbors(a), around_b = neighbors(b);
  std::vector<int> common;
  std::set_intersection(around_a.begin(), around_a.end(), around_b.begin(), around_b.end(),
                        std::back_inserter(common));
  if (common != opposite) return false;
  // An edge (c, d) in both links (faces acd and bcd): collapsing would fold a tetrahedron.
  if (common.size() == 2 && has_face(a, common[0], common[1]) && has_face(b, common[0], common[1]))
    return false;

  if (is_boundary_vertex(a) && is_boundary_vertex(b)) {
    // The virtual boundary vertex is in both links, so it must be in the edge's link too.
    if (opposite.size() != 1) return false;
    // A virtual edge (boundary, x) in both links: triangle abx has three boundary edges.
    for (int x : common)
      if (faces_on_edge(a, x) == 1 && faces_on_edge(b, x) == 1) return false;
  }
  return true;
}

void CollapseMesh::remove_face(int f) {
  face_alive_[static_cast<size_t>(f)] = 0;
  for (int w : face(f)) {
    std::vector<int>& list = vertex_faces_[static_cast<size_t>(w)];
    list.erase(std::remove(list.begin(), list.end(), f), list.end());
  }
}

void CollapseMesh::collapse(int removed, int kept) {
  const std::vector<int> incident = faces_of(removed);
  for (int f : incident) {
    std::array<int, 3>& tri = faces_[static_cast<size_t>(f)];
    if (contains(tri, kept)) {
      remove_face(f);
      continue;
    }
    for (int& w : tri)
      if (w == removed) w = kept;
    if (find_duplicate(kept, tri) >= 0)
      remove_face(f);
    else
      vertex_faces_[static_cast<size_t>(kept)].push_back(f);
  }
  vertex_faces_[static_cast<size_t>(removed)].clear();
  alive_[static_cast<size_t>(removed)] = 0;
  --alive_count_;
}

TriMesh CollapseMesh::compact(const Vertices& positions, Eigen::VectorXi& kept) const {
  std::vector<int> new_index(vertex_faces_.size(), -1);
  kept.resize(alive_count_);
  int next = 0;
  for (int v = 0; v < num_vertices(); ++v) {
    if (!alive(v)) continue;
    kept(next) = v;
    new_index[static_cast<size_t>(v)] = next++;
  }
  TriMesh result;
  result.V.resize(alive_count_, 3);
  for (int j = 0; j < alive_count_; ++j) result.V.row(j) = positions.row(kept(j));
  const auto live_faces = std::count(face_alive_.begin(), face_alive_.end(), char{1});
  result.F.resize(static_cast<Eigen::Index>(live_faces), 3);
  Eigen::Index row = 0;
  for (size_t f = 0; f < faces_.size(); ++f) {
    if (!face_alive_[f]) continue;
    for (int k = 0; k < 3; ++k)
      result.F(row, k) = new_index[static_cast<size_t>(faces_[f][static_cast<size_t>(k)])];
    ++row;
  }
  return result;
}

}  // namespace demea::detail
