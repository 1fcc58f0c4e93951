#pragma once
// Embedded deformation in plain Eigen (Sumner et al. 2007; DEMEA's EDL, paper Sec. 3.2): the one
// formula by which per-node transforms move a mesh. The EDL (engine/src/nn/edl.cpp) computes the
// same function with autograd for rotations; engine_nn_edit_test checks that the two agree.
#include "demea/geometry/mesh.hpp"
#include "demea/geometry/skinning.hpp"

namespace demea::edit {

// Per ED-graph node l an affine map A_l (3 x 3, stored row-major as 9 numbers) and a translation
// t_l. The EDL's A_l are rotations; free ED (Sumner) lets them be any matrix.
struct NodeTransforms {
  Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor> linear;       // L x 9
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> translation;  // L x 3

  // A_l = I, t_l = 0 for every node: reproduces the mesh exactly.
  static NodeTransforms identity(int nodes);
  int num_nodes() const { return static_cast<int>(linear.rows()); }
  Eigen::Matrix3d matrix(int node) const;
  void set_matrix(int node, const Eigen::Matrix3d& a);
};

// v_i' = sum_k w_ik (A_l (v_i - g_l) + g_l + t_l), l = skinning.nodes(i, k), w_ik =
// skinning.weights(i, k). V is the mesh being deformed (N x 3) and nodes its graph nodes g (L x 3).
// Throws demea::Error when the sizes of V, nodes, skinning and transforms disagree or the
// skinning names a node outside the graph.
Vertices apply_node_transforms(const Vertices& V, const Vertices& nodes, const Skinning& skinning,
                               const NodeTransforms& transforms);

// Deformed node positions g_l + t_l (L x 3). Throws demea::Error on a size mismatch.
Vertices transformed_nodes(const Vertices& nodes, const NodeTransforms& transforms);

// Length of the diagonal of the axis-aligned bounding box of V (0 for fewer than two distinct
// points). Editing tolerances and distances are stated relative to it.
double bounding_box_diagonal(const Vertices& V);

}  // namespace demea::edit
