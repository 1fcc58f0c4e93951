#pragma once
// Connectivity for edge-collapse simplification: vertex-to-face incidence that stays valid while
// vertices are merged. Positions live with the caller (the hierarchy never moves vertices, the
// ED-graph decimation does).
#include <Eigen/Core>
#include <array>
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea::detail {

class CollapseMesh {
 public:
  // Faces with a repeated vertex index and repeated faces (same vertex set) are dropped.
  explicit CollapseMesh(const TriMesh& mesh);

  int num_vertices() const { return static_cast<int>(vertex_faces_.size()); }
  int num_alive_vertices() const { return alive_count_; }
  bool alive(int v) const { return alive_[static_cast<size_t>(v)] != 0; }
  const std::vector<int>& faces_of(int v) const { return vertex_faces_[static_cast<size_t>(v)]; }
  const std::array<int, 3>& face(int f) const { return faces_[static_cast<size_t>(f)]; }

  // Vertices sharing a face with v, sorted increasingly.
  std::vector<int> neighbors(int v) const;
  int faces_on_edge(int a, int b) const;
  bool is_boundary_vertex(int v) const;  // has an edge with exactly one face

  // Link condition (Dey et al. 1998, with a virtual vertex closing the boundary): collapsing
  // (a, b) keeps the surface a manifold of the same topology. Rejects non-manifold edges, the
  // last tetrahedron, isolated triangles and collapses that would pinch two boundary loops.
  bool link_condition(int a, int b) const;

  // Merges `removed` into `kept`: faces on the edge disappear, the others are relinked to `kept`
  // (keeping their orientation), and a relinked face that duplicates an existing one is dropped.
  void collapse(int removed, int kept);

  // Surviving vertices in increasing index order (`kept`) and surviving faces in face order,
  // renumbered; vertex positions are `positions` rows of `kept`.
  TriMesh compact(const Vertices& positions, Eigen::VectorXi& kept) const;

 private:
  bool has_face(int a, int b, int c) const;
  int find_duplicate(int v, const std::array<int, 3>& tri) const;  // face of v with tri's vertices
  void remove_face(int f);

  std::vector<std::array<int, 3>> faces_;
  std::vector<char> face_alive_;
  std::vector<std::vector<int>> vertex_faces_;
  std::vector<char> alive_;
  int alive_count_ = 0;
};

}  // namespace demea::detail
