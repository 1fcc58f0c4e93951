#pragma once
// Spiral neighbourhoods (Neural 3DMM, supplement S.9.1).
#include "demea/mesh.hpp"

namespace demea {

using Spirals = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;  // N x S

// Default spiral length for a mesh: 1 + ceil(mean vertex valence) + 2, i.e. the vertex, a full
// average 1-ring and the first two vertices of the 2-ring. On valence-6 meshes this is Neural
// 3DMM's default of 9. Capped at the number of vertices + 1.
int default_spiral_length(const TriMesh& mesh);

// Row i: vertex i, then its 1-ring in the orientation given by the face winding, then the 2-ring
// in the same rotational order, and so on; truncated to `length` entries and padded with
// `mesh.num_vertices()` (the index of a zero dummy vertex). With dilation d > 1 every d-th entry
// after the first is taken (so the spiral reaches d times further).
// The starting neighbour of the 1-ring is the neighbour with the smallest index; in each
// connected component the orientation follows the faces around the vertex. Boundary vertices
// start their ring at the boundary edge so that the walk covers every neighbour. A non-manifold
// edge (used by more than two faces) makes the vertex fall back to breadth-first order by
// increasing vertex index for its rings; that never fails.
Spirals compute_spirals(const TriMesh& mesh, int length, int dilation = 1);

}  // namespace demea
