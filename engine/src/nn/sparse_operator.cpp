#include "nn/sparse_operator.hpp"

#include <ATen/Parallel.h>
#include <torch/autograd.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "demea/core/error.hpp"

namespace demea::nn {

namespace {

// Measured reason for a hand-written kernel: LibTorch 1.13's COO product costs 19 ms for the
// 6890-vertex EDL at batch 1 and its backward re-sorts the transposed matrix on every call; this
// row loop does the same product in well under a millisecond.
SparseOperator::Rows compress(const SparseMatrix& m) {
  Eigen::SparseMatrix<double, Eigen::RowMajor, int> rows = m;
  rows.makeCompressed();
  const int64_t nnz = rows.nonZeros();
  SparseOperator::Rows out;
  out.offsets = at::empty({rows.rows() + 1}, at::kLong);
  out.columns = at::empty({nnz}, at::kInt);
  out.values_double = at::empty({nnz}, at::kDouble);
  std::copy(rows.outerIndexPtr(), rows.outerIndexPtr() + rows.rows() + 1, out.offsets.data_ptr<int64_t>());
  std::copy(rows.innerIndexPtr(), rows.innerIndexPtr() + nnz, out.columns.data_ptr<int32_t>());
  std::copy(rows.valuePtr(), rows.valuePtr() + nnz, out.values_double.data_ptr<double>());
  out.values_float = out.values_double.to(at::kFloat);
  return out;
}

// One output row with kFeatures fixed at compile time (3 coordinates; the EDL's 12 numbers per
// node), summed in registers. Eigen's fixed-size packets, because GCC 12 vectorised the loop over
// the row's entries instead (gathering strided features), 3x slower for the EDL.
template <typename T, int kFeatures>
void multiply_row_fixed(const int32_t* columns, const T* values, int64_t begin, int64_t end, const T* x,
                        T* out) {
  using Block = Eigen::Matrix<T, kFeatures, 1>;
  Block sum = Block::Zero();
  for (int64_t j = begin; j < end; ++j)
    sum.noalias() += values[j] * Eigen::Map<const Block>(x + static_cast<int64_t>(columns[j]) * kFeatures);
  Eigen::Map<Block> result(out);
  result = sum;
}

// One output row of any width, with Eigen's explicit SIMD packets (measured: GCC 12 left the plain
// loop over runtime features scalar, 40% of the decoder).
template <typename T>
void multiply_row_runtime(const int32_t* columns, const T* values, int64_t begin, int64_t end,
                          const T* x, T* out, int64_t features) {
  using Row = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  Eigen::Map<Row> sum(out, features);
  if (begin == end) {
    sum.setZero();
    return;
  }
  // The first entry assigns, so a gather row (one entry) is a single pass over its output.
  sum.noalias() = values[begin] * Eigen::Map<const Row>(x + static_cast<int64_t>(columns[begin]) * features, features);
  for (int64_t j = begin + 1; j < end; ++j)
    sum.noalias() += values[j] * Eigen::Map<const Row>(x + static_cast<int64_t>(columns[j]) * features, features);
}

// Rows [begin, end) of the batch-flattened product for a multiple of 8 features, in GCC's vector
// extension (32-byte vectors: AVX2 registers in the clone below; Eigen's packets would follow the
// build's SSE2 baseline whatever the function's target). The sums stay in registers.
template <typename T, int kFeatures>
[[gnu::always_inline]] inline void multiply_wide_rows(const int64_t* offsets, const int32_t* columns,
                                                      const T* values, const T* x, T* y, int64_t begin,
                                                      int64_t end, int64_t rows, int64_t cols) {
  using Vector [[gnu::vector_size(32)]] = T;
  constexpr int kLanes = static_cast<int>(32 / sizeof(T)), kVectors = kFeatures / kLanes;
  for (int64_t item = begin; item < end; ++item) {
    const int64_t r = item % rows;
    const T* xb = x + item / rows * cols * kFeatures;
    Vector sum[kVectors];
#pragma GCC unroll 16
    for (int v = 0; v < kVectors; ++v) sum[v] = Vector{};
    for (int64_t j = offsets[r]; j < offsets[r + 1]; ++j) {
      const T value = values[j];
      const T* row = xb + static_cast<int64_t>(columns[j]) * kFeatures;
#pragma GCC unroll 16
      for (int v = 0; v < kVectors; ++v) {
        Vector in;
        std::memcpy(&in, row + v * kLanes, sizeof in);
        sum[v] += value * in;
      }
    }
    std::memcpy(y + item * kFeatures, sum, sizeof sum);
  }
}

// Measured reason: the spiral gathers and the upsampling's combinations (16 to 128 features) took
// 30% of the batch-1 decoder in SSE2; with AVX2 and FMA, where the CPU has them, the decoder went
// from 0.46 to 0.41 ms and the DEMEA training step from 15 to 13.4 ms.
#if defined(__x86_64__)
template <typename T, int kFeatures>
__attribute__((target("avx2,fma"))) void multiply_wide_rows_avx2(const int64_t* offsets, const int32_t* columns,
                                                                const T* values, const T* x, T* y,
                                                                int64_t begin, int64_t end, int64_t rows,
                                                                int64_t cols) {
  multiply_wide_rows<T, kFeatures>(offsets, columns, values, x, y, begin, end, rows, cols);
}
#endif

template <typename T, int kFeatures>
void multiply_wide_rows_dispatched(const int64_t* offsets, const int32_t* columns, const T* values, const T* x,
                                   T* y, int64_t begin, int64_t end, int64_t rows, int64_t cols) {
#if defined(__x86_64__)
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (avx2) return multiply_wide_rows_avx2<T, kFeatures>(offsets, columns, values, x, y, begin, end, rows, cols);
#endif
  multiply_wide_rows<T, kFeatures>(offsets, columns, values, x, y, begin, end, rows, cols);
}

template <typename T, int kFeatures>
void multiply_rows(const SparseOperator::Rows& m, const T* values, const T* x, T* y, int64_t batch,
                   int64_t rows, int64_t cols, int64_t runtime_features) {
  const int64_t features = kFeatures > 0 ? kFeatures : runtime_features;
  const auto* offsets = m.offsets.data_ptr<int64_t>();
  const auto* columns = m.columns.data_ptr<int32_t>();
  // Grain: about 64k multiply-adds per task. Waking a second thread costs more than a smaller task
  // saves (measured: the batch-1 decoder was slower at 2 threads than at 1 with 2048 rows a task).
  const int64_t per_row = std::max<int64_t>(1, features * m.columns.numel() / std::max<int64_t>(1, rows));
  const int64_t grain = std::max<int64_t>(1, 65536 / per_row);
  at::parallel_for(0, batch * rows, grain, [&](int64_t begin, int64_t end) {
    if constexpr (kFeatures > 0 && kFeatures % 8 == 0) {
      multiply_wide_rows_dispatched<T, kFeatures>(offsets, columns, values, x, y, begin, end, rows, cols);
      return;
    }
    for (int64_t item = begin; item < end; ++item) {
      const int64_t b = item / rows, r = item % rows;
      const T* xb = x + b * cols * features;
      if constexpr (kFeatures > 0)
        multiply_row_fixed<T, kFeatures>(columns, values, offsets[r], offsets[r + 1], xb, y + item * features);
      else
        multiply_row_runtime<T>(columns, values, offsets[r], offsets[r + 1], xb, y + item * features, features);
    }
  });
}

template <typename T>
void multiply_typed(const SparseOperator::Rows& m, const T* values, const T* x, T* y, int64_t batch,
                    int64_t rows, int64_t cols, int64_t features) {
  if (features == 3)
    multiply_rows<T, 3>(m, values, x, y, batch, rows, cols, features);
  else if (features == 12)
    multiply_rows<T, 12>(m, values, x, y, batch, rows, cols, features);
  else if (features == 16)
    multiply_rows<T, 16>(m, values, x, y, batch, rows, cols, features);
  else if (features == 32)
    multiply_rows<T, 32>(m, values, x, y, batch, rows, cols, features);
  else if (features == 64)
    multiply_rows<T, 64>(m, values, x, y, batch, rows, cols, features);
  else if (features == 128)
    multiply_rows<T, 128>(m, values, x, y, batch, rows, cols, features);
  else
    multiply_rows<T, 0>(m, values, x, y, batch, rows, cols, features);
}

// Tensors on another device (CUDA): the same product from LibTorch's own gather and scatter-add;
// the CPU keeps the kernel above.
at::Tensor multiply_any_device(const SparseOperator::Rows& m, int64_t rows, const at::Tensor& x) {
  const auto device = x.device();
  const auto offsets = m.offsets.to(device);
  const auto row_of = at::repeat_interleave(at::arange(rows, offsets.options()),
                                            offsets.slice(0, 1) - offsets.slice(0, 0, rows));
  const auto values = (x.scalar_type() == at::kDouble ? m.values_double : m.values_float).to(device);
  const auto gathered = x.index_select(1, m.columns.to(device).to(at::kLong)) * values.view({1, -1, 1});
  return at::zeros({x.size(0), rows, x.size(2)}, x.options()).index_add_(1, row_of, gathered);
}

at::Tensor multiply(const SparseOperator::Rows& m, int64_t rows, int64_t cols, const at::Tensor& x) {
  if (x.dim() != 3 || x.size(1) != cols)
    throw Error("sparse product: expected features [batch, " + std::to_string(cols) + ", F]");
  if (!x.is_cpu()) return multiply_any_device(m, rows, x);
  auto input = x.contiguous();
  auto y = at::empty({x.size(0), rows, x.size(2)}, x.options());
  if (x.scalar_type() == at::kFloat)
    multiply_typed(m, m.values_float.data_ptr<float>(), input.data_ptr<float>(), y.data_ptr<float>(),
                  x.size(0), rows, cols, x.size(2));
  else if (x.scalar_type() == at::kDouble)
    multiply_typed(m, m.values_double.data_ptr<double>(), input.data_ptr<double>(), y.data_ptr<double>(),
                  x.size(0), rows, cols, x.size(2));
  else
    throw Error("sparse product: features must be float or double");
  return y;
}

void save_rows(torch::autograd::AutogradContext* ctx, const std::string& prefix, const SparseOperator::Rows& m) {
  ctx->saved_data[prefix + "offsets"] = m.offsets;
  ctx->saved_data[prefix + "columns"] = m.columns;
  ctx->saved_data[prefix + "values_float"] = m.values_float;
  ctx->saved_data[prefix + "values_double"] = m.values_double;
}

SparseOperator::Rows saved_rows(torch::autograd::AutogradContext* ctx, const std::string& prefix) {
  return {ctx->saved_data[prefix + "offsets"].toTensor(), ctx->saved_data[prefix + "columns"].toTensor(),
          ctx->saved_data[prefix + "values_float"].toTensor(), ctx->saved_data[prefix + "values_double"].toTensor()};
}

// Both matrices travel in the autograd context, so a graph stays valid on its own. The backward
// pass is itself differentiable (a SparseProduct with the roles swapped) when a graph of the
// gradient is asked for: Model::handle_jacobian's forward mode differentiates a gradient.
struct SparseProduct : torch::autograd::Function<SparseProduct> {
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& x,
                            const SparseOperator::Rows& forward_rows,
                            const SparseOperator::Rows& transposed_rows, int64_t rows) {
    const int64_t cols = x.size(1);
    save_rows(ctx, "", transposed_rows);
    save_rows(ctx, "forward_", forward_rows);
    ctx->saved_data["rows"] = rows;
    ctx->saved_data["cols"] = cols;
    return multiply(forward_rows, rows, cols, x);
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad) {
    const SparseOperator::Rows transposed = saved_rows(ctx, "");
    const int64_t rows = ctx->saved_data["rows"].toInt(), cols = ctx->saved_data["cols"].toInt();
    if (at::GradMode::is_enabled() && grad[0].requires_grad())
      return {SparseProduct::apply(grad[0], transposed, saved_rows(ctx, "forward_"), cols), at::Tensor(),
              at::Tensor(), at::Tensor()};
    return {multiply(transposed, cols, rows, grad[0]), at::Tensor(), at::Tensor(), at::Tensor()};
  }
};

}  // namespace

SparseOperator::SparseOperator(const SparseMatrix& m)
    : forward_(compress(m)), transposed_(compress(m.transpose())), rows_(m.rows()), cols_(m.cols()) {}

at::Tensor SparseOperator::apply_any_device(const at::Tensor& x) const {
  at::NoGradGuard no_grad;
  return multiply_any_device(forward_, rows_, x);
}

at::Tensor SparseOperator::apply(const at::Tensor& x) const {
  if (!x.requires_grad() || !at::GradMode::is_enabled()) return multiply(forward_, rows_, cols_, x);
  return SparseProduct::apply(x, forward_, transposed_, rows_);
}

}  // namespace demea::nn
