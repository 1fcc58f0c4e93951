#pragma once
// Spiral neighbourhoods (Neural 3DMM, supplement S.9.1).
#include "demea/geometry/mesh.hpp"

namespace demea {

using Spirals = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;  // N x S

// Default spiral length for a mesh: 1 + ceil(mean vertex valence) + 2, i.e. the vertex, a full
// average 1-ring and the first two vertices of the 2-ring. On valence-6 meshes this is Neural
// 3DMM's default of 9. Capped at the number of vertices + 1.
int default_spiral_length(const TriMesh& mesh);

// Row i: vertex i, then its 1-ring in the orientation given by the face winding (CCW around the
// normal the CCW faces define), then the 2-ring in the same rotational order, and so on.
//
// Orders, exactly:
// - 1-ring of a vertex with one consistently wound fan: the fan in CCW order. A closed fan starts
//   at the neighbour with the smallest index (a fixed choice per vertex; the template is shared by
//   every sample, so any deterministic start is consistent across a dataset). An open fan (boundary
//   vertex) starts at its boundary edge, so the walk covers every neighbour.
// - Ring r+1: for each vertex u of ring r in order, go once around u's neighbour list (its CCW fan)
//   starting just after the end of u's first run of neighbours already in the spiral, and append
//   the ones not yet in the spiral. On a manifold patch that is the side of u facing away from the
//   centre, so the new ring continues in the centre's rotational sense.
// - Fallback, never failing: a vertex whose faces do not form one consistently wound fan (an edge
//   at it used by 3+ faces, several fans meeting at it, opposite windings, or neighbours reached
//   only through a degenerate face) has its neighbour list in increasing index order. Such a
//   vertex as the centre gets every ring in increasing index order (breadth first); such a vertex
//   inside another centre's ring is walked as above with its index-ordered list.
// Each vertex appears at most once per row. The undilated sequence s_0 = i, s_1, s_2, ... stops at
// (length - 1) * dilation + 1 entries or when the vertex's component is exhausted.
// Row i is [s_0, s_d, s_2d, ..., s_(length-1)d] with d = dilation (the centre, then every d-th
// entry after it, so the spiral reaches d times further); entries past the end of the sequence
// are `mesh.num_vertices()` (the index of a zero dummy vertex), so padding only ever ends a row.
// Throws demea::Error for an invalid mesh (see validate_mesh), length < 1 or dilation < 1.
Spirals compute_spirals(const TriMesh& mesh, int length, int dilation = 1);

}  // namespace demea
