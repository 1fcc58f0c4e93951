#include "demea/edit/node_transforms.hpp"

#include <string>

#include "demea/core/error.hpp"

namespace demea::edit {

NodeTransforms NodeTransforms::identity(int nodes) {
  NodeTransforms t;
  t.linear.setZero(nodes, 9);
  t.linear.col(0).setOnes();
  t.linear.col(4).setOnes();
  t.linear.col(8).setOnes();
  t.translation.setZero(nodes, 3);
  return t;
}

Eigen::Matrix3d NodeTransforms::matrix(int node) const {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(linear.row(node).data());
}

void NodeTransforms::set_matrix(int node, const Eigen::Matrix3d& a) {
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(linear.row(node).data()) = a;
}

namespace {

void check_sizes(const Vertices& nodes, const NodeTransforms& transforms) {
  if (transforms.linear.rows() != nodes.rows() || transforms.translation.rows() != nodes.rows())
    throw Error("node transforms for " + std::to_string(transforms.linear.rows()) + " nodes, the graph has " +
                std::to_string(nodes.rows()));
}

}  // namespace

Vertices apply_node_transforms(const Vertices& V, const Vertices& nodes, const Skinning& skinning,
                               const NodeTransforms& transforms) {
  check_sizes(nodes, transforms);
  if (skinning.nodes.rows() != V.rows() || skinning.weights.rows() != V.rows() ||
      skinning.weights.cols() != skinning.nodes.cols())
    throw Error("skinning for " + std::to_string(skinning.nodes.rows()) + " vertices, the mesh has " +
                std::to_string(V.rows()));
  if (skinning.nodes.size() > 0 && (skinning.nodes.minCoeff() < 0 || skinning.nodes.maxCoeff() >= nodes.rows()))
    throw Error("skinning refers to a node outside the ED graph");
  Vertices out(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector3d p = V.row(i).transpose();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int k = 0; k < skinning.k(); ++k) {
      const int l = skinning.nodes(i, k);
      const Eigen::Vector3d g = nodes.row(l).transpose();
      sum += skinning.weights(i, k) *
             (transforms.matrix(l) * (p - g) + g + transforms.translation.row(l).transpose());
    }
    out.row(i) = sum.transpose();
  }
  return out;
}

Vertices transformed_nodes(const Vertices& nodes, const NodeTransforms& transforms) {
  check_sizes(nodes, transforms);
  return nodes + transforms.translation;
}

double bounding_box_diagonal(const Vertices& V) {
  if (V.rows() == 0) return 0.0;
  return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

}  // namespace demea::edit
