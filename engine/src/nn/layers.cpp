#include "nn/layers.hpp"

#include <vector>

#include "demea/error.hpp"

namespace demea::nn {

at::Tensor to_tensor(const Vertices& v, at::ScalarType dtype) {
  return at::from_blob(const_cast<double*>(v.data()), {v.rows(), 3}, at::kDouble).to(dtype).clone();
}

Vertices to_vertices(const at::Tensor& t) {
  auto d = t.detach().to(at::kDouble).contiguous();
  Vertices v(d.size(0), 3);
  std::copy(d.data_ptr<double>(), d.data_ptr<double>() + d.numel(), v.data());
  return v;
}

SpiralConvImpl::SpiralConvImpl(const Spirals& spirals, int in_features, int out_features)
    : vertices_(spirals.rows()), length_(spirals.cols()) {
  auto idx = at::empty({vertices_ * length_}, at::kLong);
  auto* p = idx.data_ptr<int64_t>();
  for (int64_t i = 0; i < vertices_; ++i)
    for (int64_t s = 0; s < length_; ++s) {
      const int value = spirals(i, s);
      if (value < 0 || value > vertices_) throw Error("spiral index out of range");
      p[i * length_ + s] = value;
    }
  indices_ = register_buffer("spiral_indices", idx);
  linear = register_module("linear", torch::nn::Linear(length_ * in_features, out_features));
}

at::Tensor SpiralConvImpl::forward(const at::Tensor& x) {
  const auto batch = x.size(0), features = x.size(2);
  auto padded = at::cat({x, at::zeros({batch, 1, features}, x.options())}, 1);
  auto gathered = padded.index_select(1, indices_.to(at::kLong)).view({batch, vertices_, length_ * features});
  return linear->forward(gathered);
}

ChebConvImpl::ChebConvImpl(const SparseMatrix& scaled_laplacian, int order, int in_features,
                           int out_features)
    : order_(order) {
  if (order < 1) throw Error("Chebyshev order must be at least 1");
  laplacian_ = SparseOperator(scaled_laplacian);
  linear = register_module("linear", torch::nn::Linear(order * in_features, out_features));
}

at::Tensor ChebConvImpl::forward(const at::Tensor& x) {
  std::vector<at::Tensor> terms{x};
  if (order_ > 1) terms.push_back(laplacian_.apply(x));
  for (int k = 2; k < order_; ++k)
    terms.push_back(2 * laplacian_.apply(terms[k - 1]) - terms[k - 2]);
  return linear->forward(at::cat(terms, 2));
}

PoolImpl::PoolImpl(const SparseMatrix& matrix) : matrix_(matrix) {}

GraphConvImpl::GraphConvImpl(const Spirals& spirals, const SparseMatrix& laplacian, int order,
                             int in_features, int out_features) {
  if (order == 0)
    spiral_ = register_module("spiral", SpiralConv(spirals, in_features, out_features));
  else
    cheb_ = register_module("cheb", ChebConv(laplacian, order, in_features, out_features));
}

at::Tensor GraphConvImpl::forward(const at::Tensor& x) {
  return spiral_ ? spiral_->forward(x) : cheb_->forward(x);
}

}  // namespace demea::nn
