#include "nn/layers.hpp"

#include <vector>

#include "demea/error.hpp"

namespace demea::nn {

at::Tensor to_torch_sparse(const SparseMatrix& m, at::ScalarType dtype) {
  std::vector<int64_t> rows, cols;
  std::vector<double> values;
  rows.reserve(static_cast<size_t>(m.nonZeros()));
  cols.reserve(rows.capacity());
  values.reserve(rows.capacity());
  for (int r = 0; r < m.outerSize(); ++r)
    for (SparseMatrix::InnerIterator it(m, r); it; ++it) {
      rows.push_back(it.row());
      cols.push_back(it.col());
      values.push_back(it.value());
    }
  const auto nnz = static_cast<int64_t>(values.size());
  auto index = at::empty({2, nnz}, at::kLong);
  std::copy(rows.begin(), rows.end(), index.data_ptr<int64_t>());
  std::copy(cols.begin(), cols.end(), index.data_ptr<int64_t>() + nnz);
  auto value = at::from_blob(values.data(), {nnz}, at::kDouble).clone().to(dtype);
  return at::sparse_coo_tensor(index, value, {m.rows(), m.cols()}).coalesce();
}

at::Tensor to_tensor(const Vertices& v, at::ScalarType dtype) {
  return at::from_blob(const_cast<double*>(v.data()), {v.rows(), 3}, at::kDouble).to(dtype).clone();
}

Vertices to_vertices(const at::Tensor& t) {
  auto d = t.detach().to(at::kDouble).contiguous();
  Vertices v(d.size(0), 3);
  std::copy(d.data_ptr<double>(), d.data_ptr<double>() + d.numel(), v.data());
  return v;
}

at::Tensor sparse_apply(const at::Tensor& sparse, const at::Tensor& x) {
  const auto batch = x.size(0), n = x.size(1), features = x.size(2);
  auto columns = x.permute({1, 0, 2}).reshape({n, batch * features});
  auto y = at::mm(sparse, columns);  // [rows, B*F]
  return y.view({sparse.size(0), batch, features}).permute({1, 0, 2});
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
  laplacian_ = register_buffer("laplacian", to_torch_sparse(scaled_laplacian));
  linear = register_module("linear", torch::nn::Linear(order * in_features, out_features));
}

at::Tensor ChebConvImpl::forward(const at::Tensor& x) {
  std::vector<at::Tensor> terms{x};
  if (order_ > 1) terms.push_back(sparse_apply(laplacian_, x));
  for (int k = 2; k < order_; ++k)
    terms.push_back(2 * sparse_apply(laplacian_, terms[k - 1]) - terms[k - 2]);
  return linear->forward(at::cat(terms, 2));
}

PoolImpl::PoolImpl(const SparseMatrix& matrix) {
  matrix_ = register_buffer("matrix", to_torch_sparse(matrix));
}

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
