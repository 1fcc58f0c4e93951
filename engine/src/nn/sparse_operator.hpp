#pragma once
// A fixed sparse matrix applied to batched features, differentiable in the features (private to
// demea_nn). Every sparse product of the networks goes through it: hierarchy resampling, Chebyshev
// Laplacians and the embedded deformation layer.
#include <ATen/ATen.h>

#include "demea/template/hierarchy.hpp"

namespace demea::nn {

class SparseOperator {
 public:
  SparseOperator() = default;
  // Keeps M and its transpose in compressed-row form, in float and double.
  explicit SparseOperator(const SparseMatrix& m);

  // y = M x per batch item: x [B, cols, F] (float or double, any strides) -> [B, rows, F]. The
  // gradient flows to x (M^T dy); M itself is constant.
  at::Tensor apply(const at::Tensor& x) const;
  // The product as apply() computes it for tensors off the CPU (LibTorch's gather and scatter-add,
  // any device), without gradient; public so that tests compare it with the CPU kernel.
  at::Tensor apply_any_device(const at::Tensor& x) const;

  int64_t rows() const { return rows_; }
  int64_t cols() const { return cols_; }
  int64_t nonzeros() const { return forward_.columns.numel(); }

  // One compressed-row matrix: offsets [rows + 1] int64, columns [nnz] int32, values per dtype.
  struct Rows {
    at::Tensor offsets, columns, values_float, values_double;
  };

 private:
  Rows forward_, transposed_;
  int64_t rows_ = 0, cols_ = 0;
};

}  // namespace demea::nn
