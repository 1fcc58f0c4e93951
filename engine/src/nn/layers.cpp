#include "nn/layers.hpp"

#include <vector>

#include "demea/core/error.hpp"
#include "nn/dense_product.hpp"

namespace demea::nn {

at::Tensor to_tensor(const Vertices& v, at::ScalarType dtype) {
  return at::from_blob(const_cast<double*>(v.data()), {v.rows(), 3}, at::kDouble).to(dtype).clone();
}

Vertices to_vertices(const at::Tensor& t) {
  auto d = t.detach().cpu().to(at::kDouble).contiguous();
  Vertices v(d.size(0), 3);
  std::copy(d.data_ptr<double>(), d.data_ptr<double>() + d.numel(), v.data());
  return v;
}

namespace {

// The spiral gather as a 0/1 matrix of (N * S) x N: row i * S + s picks vertex spirals(i, s) and
// the dummy index N has no entry, so it reads as zero. Measured reason: LibTorch 1.13's
// index_select on dimension 1 copies one slice per index through a TensorIterator and took two
// thirds of the decoder's time; the sparse product (forward M, backward M^T) does the same gather.
SparseMatrix spiral_gather_matrix(const Spirals& spirals) {
  const int64_t vertices = spirals.rows(), length = spirals.cols();
  std::vector<Eigen::Triplet<double>> picks;
  picks.reserve(static_cast<size_t>(vertices * length));
  for (int64_t i = 0; i < vertices; ++i)
    for (int64_t s = 0; s < length; ++s) {
      const int value = spirals(i, s);
      if (value < 0 || value > vertices) throw Error("spiral index out of range");
      if (value < vertices) picks.emplace_back(static_cast<int>(i * length + s), value, 1.0);
    }
  SparseMatrix gather(vertices * length, vertices);
  gather.setFromTriplets(picks.begin(), picks.end());
  return gather;
}

}  // namespace

SpiralConvImpl::SpiralConvImpl(const Spirals& spirals, int in_features, int out_features)
    : gather_matrix_(spiral_gather_matrix(spirals)),
      gather_(gather_matrix_),
      vertices_(spirals.rows()),
      length_(spirals.cols()),
      in_features_(in_features) {
  linear = register_module("linear", torch::nn::Linear(length_ * in_features, out_features));
}

bool SpiralConvImpl::keep_only_rows(const SparseMatrix& selection) {
  if (resampled_) return false;
  if (selection.cols() != vertices_) throw Error("spiral convolution: the selection does not match its vertices");
  SparseMatrix rows = selection;
  rows.makeCompressed();
  std::vector<Eigen::Triplet<double>> picks;
  for (int64_t kept = 0; kept < rows.rows(); ++kept) {
    const auto first = rows.outerIndexPtr()[kept], end = rows.outerIndexPtr()[kept + 1];
    if (end - first != 1 || rows.valuePtr()[first] != 1.0) return false;
    const int64_t vertex = rows.innerIndexPtr()[first];
    for (int64_t s = 0; s < length_; ++s)
      picks.emplace_back(static_cast<int>(kept * length_ + s), static_cast<int>(vertex * length_ + s), 1.0);
  }
  SparseMatrix restrict_rows(rows.rows() * length_, vertices_ * length_);
  restrict_rows.setFromTriplets(picks.begin(), picks.end());
  gather_matrix_ = restrict_rows * gather_matrix_;
  gather_ = SparseOperator(gather_matrix_);
  vertices_ = rows.rows();
  return true;
}

void SpiralConvImpl::resample_input(const SparseMatrix& resampling) {
  if (resampled_ || resampling.rows() != vertices_)
    throw Error("spiral convolution: the resampling does not match its vertices");
  // (G R) has rows i * S + s; the combination wants them as row i, column j * S + s.
  const SparseMatrix gathered = gather_matrix_ * resampling;
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<size_t>(gathered.nonZeros()));
  for (int row = 0; row < gathered.outerSize(); ++row)
    for (SparseMatrix::InnerIterator it(gathered, row); it; ++it)
      entries.emplace_back(static_cast<int>(it.row() / length_),
                           static_cast<int>(it.col() * length_ + it.row() % length_), it.value());
  SparseMatrix combination(vertices_, resampling.cols() * length_);
  combination.setFromTriplets(entries.begin(), entries.end());
  combine_ = SparseOperator(combination);
  resampled_ = true;
}

at::Tensor SpiralConvImpl::forward(const at::Tensor& x) {
  const auto batch = x.size(0), features = x.size(2);
  if (!resampled_) {
    // One product (bias fused) on the rows of all batch items.
    return linear_map(gather_.apply(x).view({batch, vertices_, length_ * features}), linear->weight, linear->bias);
  }
  // The weight [Fout, S * Fin] read as [Fout * S, Fin] (no copy) gives x_j W_s^T for every spiral
  // position at once, in column o * S + s; the transpose to rows (j, s) copies only the small result.
  const auto outputs = linear->weight.size(0);
  auto coarse = linear_map(x, linear->weight.view({outputs * length_, in_features_}))
                    .view({batch, x.size(1), outputs, length_})
                    .transpose(2, 3)
                    .reshape({batch, x.size(1) * length_, outputs});
  return combine_.apply(coarse) + linear->bias;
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
  return linear_map(at::cat(terms, 2), linear->weight, linear->bias);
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
