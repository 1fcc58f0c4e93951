#include "nn/edl.hpp"

#include <vector>

#include "demea/error.hpp"
#include "nn/layers.hpp"

namespace demea::nn {

at::Tensor euler_to_rotation(const at::Tensor& angles) {
  auto ca = angles.select(-1, 0).cos(), sa = angles.select(-1, 0).sin();
  auto cb = angles.select(-1, 1).cos(), sb = angles.select(-1, 1).sin();
  auto cc = angles.select(-1, 2).cos(), sc = angles.select(-1, 2).sin();
  auto entries = at::stack({cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa,  //
                            sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa,  //
                            -sb, cb * sa, cb * ca},
                           -1);
  auto shape = angles.sizes().vec();
  shape.back() = 3;
  shape.push_back(3);
  return entries.view(shape);
}

namespace {

SparseMatrix deformation_matrix(const Vertices& V, const EDGraph& graph, const Skinning& skinning) {
  const int n = static_cast<int>(V.rows()), k = skinning.k(), nodes = graph.num_nodes();
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<size_t>(n) * k * 4);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < k; ++j) {
      const int l = skinning.nodes(i, j);
      const double w = skinning.weights(i, j);
      const Eigen::RowVector3d offset = V.row(i) - graph.positions.row(l);
      for (int c = 0; c < 3; ++c) triplets.emplace_back(i, 4 * l + c, w * offset(c));
      triplets.emplace_back(i, 4 * l + 3, w);
    }
  SparseMatrix C(n, 4 * nodes);
  C.setFromTriplets(triplets.begin(), triplets.end());
  return C;
}

}  // namespace

EmbeddedDeformationImpl::EmbeddedDeformationImpl(const Vertices& template_vertices,
                                                 const EDGraph& graph, const Skinning& skinning) {
  const int n = static_cast<int>(template_vertices.rows()), nodes = graph.num_nodes();
  if (skinning.nodes.rows() != n || skinning.weights.rows() != n ||
      skinning.weights.cols() != skinning.nodes.cols())
    throw Error("skinning does not match the template mesh");
  if (skinning.nodes.size() > 0 &&
      (skinning.nodes.minCoeff() < 0 || skinning.nodes.maxCoeff() >= nodes))
    throw Error("skinning refers to a node outside the ED graph");
  deformation_ = SparseOperator(deformation_matrix(template_vertices, graph, skinning));
  template_ = register_buffer("template", to_tensor(template_vertices));
  nodes_ = register_buffer("nodes", to_tensor(graph.positions));

  std::vector<int64_t> from, to;
  std::vector<bool> has_neighbour(static_cast<size_t>(nodes), false);
  for (int e = 0; e < graph.edges.rows(); ++e) {
    const int a = graph.edges(e, 0), b = graph.edges(e, 1);
    if (a < 0 || b < 0 || a >= nodes || b >= nodes) throw Error("ED-graph edge out of range");
    from.insert(from.end(), {a, b});
    to.insert(to.end(), {b, a});
    has_neighbour[static_cast<size_t>(a)] = has_neighbour[static_cast<size_t>(b)] = true;
  }
  auto isolated = at::zeros({nodes}, at::kBool);
  for (int l = 0; l < nodes; ++l) isolated[l] = !has_neighbour[static_cast<size_t>(l)];
  edge_from_ = register_buffer("edge_from", at::tensor(from, at::kLong));
  edge_to_ = register_buffer("edge_to", at::tensor(to, at::kLong));
  isolated_ = register_buffer("isolated", isolated);
}

at::Tensor EmbeddedDeformationImpl::forward(const at::Tensor& rotations, const at::Tensor& translations) {
  const auto batch = rotations.size(0), nodes = rotations.size(1);
  auto identity = at::eye(3, rotations.options());
  auto q = at::cat({(rotations - identity).transpose(-1, -2), translations.unsqueeze(-2)}, -2)
               .reshape({batch, nodes * 4, 3});
  return deformation_.apply(q) + template_.to(q.scalar_type());
}

at::Tensor EmbeddedDeformationImpl::deformed_nodes(const at::Tensor& translations) const {
  return translations + nodes_.to(translations.scalar_type());
}

at::Tensor EmbeddedDeformationImpl::local_procrustes(const at::Tensor& nodes) const {
  at::NoGradGuard no_grad;
  auto x = nodes.detach();
  const auto batch = x.size(0), count = x.size(1);
  // Module::to(dtype) converts integer buffers too; index with int64 whatever happened.
  const auto from = edge_from_.to(at::kLong), to = edge_to_.to(at::kLong);
  auto g = nodes_.to(x.scalar_type());
  auto before = g.index_select(0, to) - g.index_select(0, from);               // [E, 3]
  auto after = x.index_select(1, to) - x.index_select(1, from);                // [B, E, 3]
  auto outer = before.unsqueeze(0).unsqueeze(-1) * after.unsqueeze(-2);                   // [B, E, 3, 3]
  auto covariance = at::zeros({batch, count, 3, 3}, x.options()).index_add_(1, from, outer);
  auto [u, s, vh] = at::linalg_svd(covariance);
  auto v = vh.transpose(-1, -2);
  auto det = at::linalg_det(at::matmul(v, u.transpose(-1, -2)));
  auto d = at::where(det < 0, -at::ones_like(det), at::ones_like(det));
  auto correction = at::ones({batch, count, 3}, x.options());
  correction.select(-1, 2).copy_(d);
  auto rotation = at::matmul(v * correction.unsqueeze(-2), u.transpose(-1, -2));
  auto identity = at::eye(3, x.options()).expand({batch, count, 3, 3});
  return at::where(isolated_.to(at::kBool).view({1, count, 1, 1}), identity, rotation);
}

}  // namespace demea::nn
