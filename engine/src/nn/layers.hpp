#pragma once
// Graph layers on a mesh hierarchy (private to demea_nn). Features are [batch, vertices, channels].
#include <ATen/ATen.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include "demea/template/hierarchy.hpp"
#include "demea/geometry/mesh.hpp"
#include "demea/template/spirals.hpp"
#include "nn/sparse_operator.hpp"

namespace demea::nn {

// N x 3 positions -> [N, 3] tensor of the given dtype, and back.
at::Tensor to_tensor(const Vertices& v, at::ScalarType dtype = at::kFloat);
Vertices to_vertices(const at::Tensor& t);  // t: [N, 3], any floating dtype

// Spiral convolution (Neural 3DMM): gathers the S spiral neighbours of every vertex (index N means
// the dummy vertex, which reads as zero so it never carries a feature) and applies one Linear of
// S*Fin -> Fout.
class SpiralConvImpl : public torch::nn::Module {
 public:
  SpiralConvImpl(const Spirals& spirals, int in_features, int out_features);
  at::Tensor forward(const at::Tensor& x);

  // Two exact reorderings with the same weights (results equal up to float rounding), for a
  // resampling next to the convolution:
  // - keep_only_rows: a following selection (each row one 1, the hierarchy's downsampling) is
  //   folded in, so the convolution runs only on the vertices that survive. An ELU between the two
  //   commutes with a selection. Returns false, changing nothing, if the matrix is not a selection
  //   or the input is already resampled.
  bool keep_only_rows(const SparseMatrix& selection);
  // - resample_input: a preceding resampling R (fine x coarse, the hierarchy's upsampling) is
  //   folded in, so forward takes coarse features. The linear map then runs on the coarse
  //   vertices, y_i = b + sum_s sum_j (G_s R)_ij (W_s x_j), a quarter of the multiply-adds.
  void resample_input(const SparseMatrix& resampling);

  int64_t num_vertices() const { return vertices_; }
  torch::nn::Linear linear{nullptr};

 private:
  SparseMatrix gather_matrix_;  // (N * S) x N, one 1 per row; none for the dummy index
  SparseOperator gather_;       // gather_matrix_ (possibly restricted to kept rows)
  SparseOperator combine_;      // after resample_input: N x (coarse * S)
  bool resampled_ = false;
  int64_t vertices_, length_, in_features_;
};
TORCH_MODULE(SpiralConv);

// Chebyshev spectral convolution of order K (Defferrard et al.) with the scaled Laplacian L~:
// T0 = x, T1 = L~x, Tk = 2 L~ T(k-1) - T(k-2); y = Linear(concat(T0..T(K-1))).
class ChebConvImpl : public torch::nn::Module {
 public:
  ChebConvImpl(const SparseMatrix& scaled_laplacian, int order, int in_features, int out_features);
  at::Tensor forward(const at::Tensor& x);

  torch::nn::Linear linear{nullptr};

 private:
  SparseOperator laplacian_;
  int order_;
};
TORCH_MODULE(ChebConv);

// A fixed sparse resampling (hierarchy down/up matrix), applied batched.
class PoolImpl : public torch::nn::Module {
 public:
  explicit PoolImpl(const SparseMatrix& matrix);
  at::Tensor forward(const at::Tensor& x) { return matrix_.apply(x); }

 private:
  SparseOperator matrix_;
};
TORCH_MODULE(Pool);

// A graph convolution of either kind behind one interface (the architectures choose per layer).
class GraphConvImpl : public torch::nn::Module {
 public:
  // order == 0 selects the spiral convolution, order >= 1 a Chebyshev convolution of that order.
  GraphConvImpl(const Spirals& spirals, const SparseMatrix& laplacian, int order, int in_features,
                int out_features);
  at::Tensor forward(const at::Tensor& x);
  // The spiral convolution, or null for a Chebyshev one (which needs its whole level).
  SpiralConv spiral() const { return spiral_; }

 private:
  SpiralConv spiral_{nullptr};
  ChebConv cheb_{nullptr};
};
TORCH_MODULE(GraphConv);

}  // namespace demea::nn
