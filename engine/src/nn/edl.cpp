#include "nn/edl.hpp"

#include <torch/autograd.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "demea/core/error.hpp"
#include "nn/layers.hpp"

namespace demea::nn {

namespace {

at::Tensor matrix_from_rows(const std::vector<at::Tensor>& entries, const at::Tensor& like) {
  auto shape = like.sizes().vec();
  shape.back() = 3;
  shape.push_back(3);
  return at::stack(entries, -1).view(shape);
}

at::Tensor unit(const at::Tensor& v) { return v / v.norm(2, -1, true).clamp_min(1e-8); }

// Whether autograd will record an operation on t: otherwise the CPU kernels below replace chains
// of small LibTorch operations. Measured reason: at batch 1 each operation costs a few
// microseconds of dispatch, and the EDL's 40 took 0.12 ms of the 0.55 ms decoder.
bool records_graph(const at::Tensor& t) { return at::GradMode::is_enabled() && t.requires_grad(); }

bool runs_kernel(const at::Tensor& t) {
  return !records_graph(t) && t.is_cpu() && (t.scalar_type() == at::kFloat || t.scalar_type() == at::kDouble);
}

// The matrices of euler_to_rotation below, row-major, for `count` contiguous angle triples.
template <typename T>
void euler_rotations(const T* angles, T* out, int64_t count) {
  for (int64_t i = 0; i < count; ++i) {
    const T* a = angles + 3 * i;
    const T ca = std::cos(a[0]), sa = std::sin(a[0]), cb = std::cos(a[1]), sb = std::sin(a[1]);
    const T cc = std::cos(a[2]), sc = std::sin(a[2]);
    const T entries[9] = {cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa,  //
                          sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa,  //
                          -sb,     cb * sa,                cb * ca};
    std::copy(entries, entries + 9, out + 9 * i);
  }
}

at::Tensor euler_to_rotation_kernel(const at::Tensor& angles) {
  const auto a = angles.contiguous();
  auto shape = a.sizes().vec();
  shape.push_back(3);
  auto out = at::empty(shape, a.options());
  AT_DISPATCH_FLOATING_TYPES(a.scalar_type(), "euler_rotations", [&] {
    euler_rotations(a.data_ptr<scalar_t>(), out.data_ptr<scalar_t>(), a.numel() / 3);
  });
  return out;
}

}  // namespace

at::Tensor euler_to_rotation(const at::Tensor& angles) {
  if (runs_kernel(angles)) return euler_to_rotation_kernel(angles);
  auto ca = angles.select(-1, 0).cos(), sa = angles.select(-1, 0).sin();
  auto cb = angles.select(-1, 1).cos(), sb = angles.select(-1, 1).sin();
  auto cc = angles.select(-1, 2).cos(), sc = angles.select(-1, 2).sin();
  return matrix_from_rows({cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa,  //
                           sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa,  //
                           -sb, cb * sa, cb * ca},
                          angles);
}

at::Tensor quaternion_to_rotation(const at::Tensor& raw) {
  const auto identity = at::tensor({1.0, 0.0, 0.0, 0.0}, raw.options());
  const auto q = unit(raw + identity);
  const auto w = q.select(-1, 0), x = q.select(-1, 1), y = q.select(-1, 2), z = q.select(-1, 3);
  return matrix_from_rows({1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
                           2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),  //
                           2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)},
                          raw);
}

at::Tensor six_d_to_rotation(const at::Tensor& raw) {
  const auto a1 = raw.narrow(-1, 0, 3) + at::tensor({1.0, 0.0, 0.0}, raw.options());
  const auto a2 = raw.narrow(-1, 3, 3) + at::tensor({0.0, 1.0, 0.0}, raw.options());
  const auto b1 = unit(a1);
  const auto b2 = unit(a2 - (b1 * a2).sum(-1, true) * b1);
  const auto b3 = at::cross(b1, b2, -1);
  return at::stack({b1, b2, b3}, -1);  // the b's are the columns
}

at::Tensor decoded_rotation(const at::Tensor& raw, Rotation rotation) {
  switch (rotation) {
    case Rotation::Quaternion: return quaternion_to_rotation(raw);
    case Rotation::SixD: return six_d_to_rotation(raw);
    case Rotation::Euler: break;
  }
  return euler_to_rotation(raw);
}

namespace {

SparseMatrix skinning_matrix(int vertices, const Skinning& skinning, int nodes) {
  const int k = skinning.k();
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<size_t>(vertices) * k);
  for (int i = 0; i < vertices; ++i)
    for (int j = 0; j < k; ++j) triplets.emplace_back(i, skinning.nodes(i, j), skinning.weights(i, j));
  SparseMatrix W(vertices, nodes);
  W.setFromTriplets(triplets.begin(), triplets.end());
  return W;
}

// p_i + M_i (p_i, 1) for every vertex, M [B, N, 12] (3 x 4 row-major per vertex), p [N, 3]
// constant. Measured reason for a kernel: LibTorch's batched 3 x 3 matmul (or a broadcast product
// and sum) over 6890 vertices cost 0.16-0.25 ms, this loop a few microseconds.
template <typename T>
void affine_forward(const T* m, const T* p, T* out, int64_t batch, int64_t vertices) {
  for (int64_t item = 0; item < batch * vertices; ++item) {
    const T* a = m + item * 12;
    const T* q = p + (item % vertices) * 3;
    for (int r = 0; r < 3; ++r)
      out[item * 3 + r] = q[r] + a[4 * r] * q[0] + a[4 * r + 1] * q[1] + a[4 * r + 2] * q[2] + a[4 * r + 3];
  }
}

template <typename T>
void affine_backward(const T* grad, const T* p, T* grad_m, int64_t batch, int64_t vertices) {
  for (int64_t item = 0; item < batch * vertices; ++item) {
    const T* q = p + (item % vertices) * 3;
    T* g = grad_m + item * 12;
    for (int r = 0; r < 3; ++r) {
      const T d = grad[item * 3 + r];
      g[4 * r] = d * q[0], g[4 * r + 1] = d * q[1], g[4 * r + 2] = d * q[2], g[4 * r + 3] = d;
    }
  }
}

// A_l = [R_l - I | t_l - (R_l - I) g_l] (3 x 4 row-major) per node: R [B, L, 9], t [B, L, 3]
// contiguous, g [L, 3].
template <typename T>
void node_affine_maps(const T* rotations, const T* translations, const T* g, T* out, int64_t batch, int64_t nodes) {
  for (int64_t item = 0; item < batch * nodes; ++item) {
    const T* r = rotations + 9 * item;
    const T* t = translations + 3 * item;
    const T* p = g + 3 * (item % nodes);
    T* a = out + 12 * item;
    for (int row = 0; row < 3; ++row) {
      T shift = t[row];
      for (int col = 0; col < 3; ++col) {
        const T linear = r[3 * row + col] - (row == col ? T(1) : T(0));
        a[4 * row + col] = linear;
        shift -= linear * p[col];
      }
      a[4 * row + 3] = shift;
    }
  }
}

struct AffinePerVertex : torch::autograd::Function<AffinePerVertex> {
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& blended,
                            const at::Tensor& positions) {
    auto m = blended.contiguous();
    auto p = positions.to(m.scalar_type()).contiguous();
    ctx->saved_data["positions"] = p;
    if (!m.is_cpu()) return affine_per_vertex_any_device(m, p);
    auto out = at::empty({m.size(0), m.size(1), 3}, m.options());
    AT_DISPATCH_FLOATING_TYPES(m.scalar_type(), "affine_forward", [&] {
      affine_forward(m.data_ptr<scalar_t>(), p.data_ptr<scalar_t>(), out.data_ptr<scalar_t>(), m.size(0), m.size(1));
    });
    return out;
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad) {
    auto p = ctx->saved_data["positions"].toTensor();
    auto g = grad[0].contiguous();
    if (!g.is_cpu()) return {affine_per_vertex_backward_any_device(g, p), at::Tensor()};
    auto grad_m = at::empty({g.size(0), g.size(1), 12}, g.options());
    AT_DISPATCH_FLOATING_TYPES(g.scalar_type(), "affine_backward", [&] {
      affine_backward(g.data_ptr<scalar_t>(), p.data_ptr<scalar_t>(), grad_m.data_ptr<scalar_t>(), g.size(0), g.size(1));
    });
    return {grad_m, at::Tensor()};
  }
};

}  // namespace

at::Tensor affine_per_vertex_any_device(const at::Tensor& m, const at::Tensor& p) {
  const auto a = m.view({m.size(0), m.size(1), 3, 4});
  return p + at::matmul(a.slice(3, 0, 3), p.unsqueeze(-1)).squeeze(-1) + a.select(3, 3);
}

at::Tensor affine_per_vertex_backward_any_device(const at::Tensor& grad, const at::Tensor& p) {
  const auto homogeneous = at::cat({p, at::ones({p.size(0), 1}, p.options())}, 1);  // [V, 4]
  return (grad.unsqueeze(-1) * homogeneous.view({1, p.size(0), 1, 4})).reshape({grad.size(0), grad.size(1), 12});
}

EmbeddedDeformationImpl::EmbeddedDeformationImpl(const Vertices& template_vertices,
                                                 const EDGraph& graph, const Skinning& skinning) {
  const int n = static_cast<int>(template_vertices.rows()), nodes = graph.num_nodes();
  if (skinning.nodes.rows() != n || skinning.weights.rows() != n ||
      skinning.weights.cols() != skinning.nodes.cols())
    throw Error("skinning does not match the template mesh");
  if (skinning.nodes.size() > 0 &&
      (skinning.nodes.minCoeff() < 0 || skinning.nodes.maxCoeff() >= nodes))
    throw Error("skinning refers to a node outside the ED graph");
  weights_ = SparseOperator(skinning_matrix(n, skinning, nodes));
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

at::Tensor EmbeddedDeformationImpl::node_maps(const at::Tensor& rotations, const at::Tensor& translations) const {
  const auto batch = rotations.size(0), nodes = rotations.size(1);
  const auto g = nodes_.to(rotations.scalar_type());
  if (runs_kernel(rotations) && runs_kernel(translations) && translations.scalar_type() == rotations.scalar_type()) {
    const auto r = rotations.contiguous(), t = translations.contiguous(), positions = g.contiguous();
    auto out = at::empty({batch, nodes, 12}, r.options());
    AT_DISPATCH_FLOATING_TYPES(r.scalar_type(), "node_affine_maps", [&] {
      node_affine_maps(r.data_ptr<scalar_t>(), t.data_ptr<scalar_t>(), positions.data_ptr<scalar_t>(),
                       out.data_ptr<scalar_t>(), batch, nodes);
    });
    return out;
  }
  auto linear = rotations - at::eye(3, rotations.options());                          // R - I
  auto shift = translations - at::matmul(linear, g.unsqueeze(-1)).squeeze(-1);       // t - (R - I) g
  return at::cat({linear, shift.unsqueeze(-1)}, -1).view({batch, nodes, 12});       // A
}

at::Tensor EmbeddedDeformationImpl::forward(const at::Tensor& rotations, const at::Tensor& translations) {
  const auto batch = rotations.size(0);
  const auto p = template_.to(rotations.scalar_type());
  auto blended = weights_.apply(node_maps(rotations, translations));                 // M = W A
  return AffinePerVertex::apply(blended.reshape({batch, -1, 12}), p);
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
