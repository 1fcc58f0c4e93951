#include "nn/dense_product.hpp"

#include <torch/autograd.h>

#include <atomic>
#include <string>
#if defined(__unix__) || defined(__APPLE__)
#include <dlfcn.h>
#endif

#include "demea/core/error.hpp"

namespace demea::nn {

namespace {

// oneDNN's row-major C = alpha op(A) op(B) + beta C (dnnl_sgemm in its C API; 0 is success).
// Measured reason: Debian's OpenBLAS 0.3.21 takes its AVX2 kernel on the CI machine's AMD CPU
// although it has AVX-512, 31 GMAC/s at one thread for the networks' shapes; oneDNN's JIT
// kernels reach about 70. LibTorch links oneDNN anyway, so it is looked up, not linked: a LibTorch
// without it (or a platform without dlsym) keeps LibTorch's own products.
using Sgemm = int (*)(char, char, int64_t, int64_t, int64_t, float, const float*, int64_t, const float*,
                      int64_t, float, float*, int64_t);

Sgemm onednn_sgemm() {
#if defined(__unix__) || defined(__APPLE__)
  static const auto found = reinterpret_cast<Sgemm>(dlsym(RTLD_DEFAULT, "dnnl_sgemm"));
  return found;
#else
  return nullptr;
#endif
}

std::atomic<bool> onednn_enabled{true};

// C [m, n] = op(A) op(B) + beta C, every matrix row-major and contiguous.
void multiply(bool transpose_a, bool transpose_b, int64_t m, int64_t n, int64_t k, const float* a,
              const float* b, float beta, float* c) {
  const int status = onednn_sgemm()(transpose_a ? 'T' : 'N', transpose_b ? 'T' : 'N', m, n, k, 1.0f, a,
                                    transpose_a ? m : k, b, transpose_b ? k : n, beta, c, n);
  if (status != 0) throw Error("oneDNN's sgemm failed (status " + std::to_string(status) + ")");
}

bool takes_fast_path(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias) {
  const auto is_cpu_float = [](const at::Tensor& t) { return t.is_cpu() && t.scalar_type() == at::kFloat; };
  return onednn_enabled && onednn_sgemm() && is_cpu_float(x) && is_cpu_float(weight) && weight.dim() == 2 &&
         (!bias.defined() || (is_cpu_float(bias) && bias.numel() == weight.size(0))) && x.dim() >= 1 &&
         x.size(-1) == weight.size(1) && x.numel() > 0 && weight.numel() > 0;
}

// x [..., K] and weight [N, K] contiguous float -> x W^T + b; an empty bias stands for none.
at::Tensor product(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias) {
  const int64_t outputs = weight.size(0), inputs = weight.size(1), rows = x.numel() / inputs;
  auto shape = x.sizes().vec();
  shape.back() = outputs;
  auto y = at::empty(shape, x.options());
  float* out = y.data_ptr<float>();
  const bool has_bias = bias.defined() && bias.numel() > 0;
  if (has_bias) {
    const auto b = bias.contiguous();
    const float* values = b.data_ptr<float>();
    for (int64_t r = 0; r < rows; ++r) std::copy(values, values + outputs, out + r * outputs);
  }
  multiply(false, true, rows, outputs, inputs, x.data_ptr<float>(), weight.data_ptr<float>(),
           has_bias ? 1.0f : 0.0f, out);
  return y;
}

struct LinearProduct : torch::autograd::Function<LinearProduct> {
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& x,
                            const at::Tensor& weight, const at::Tensor& bias) {
    auto input = x.contiguous(), w = weight.contiguous();
    ctx->save_for_backward({input, w});
    return product(input, w, bias);
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad) {
    const auto saved = ctx->get_saved_variables();
    const auto &x = saved[0], &w = saved[1];
    const int64_t outputs = w.size(0), inputs = w.size(1), rows = x.numel() / inputs;
    const auto g = grad[0].contiguous().view({rows, outputs});
    at::Tensor grad_x, grad_w, grad_b;
    if (ctx->needs_input_grad(2)) grad_b = g.sum(0);
    if (at::GradMode::is_enabled()) {  // a graph of the gradient is asked for: LibTorch's own ops
      if (ctx->needs_input_grad(0)) grad_x = at::mm(g, w).view(x.sizes());
      if (ctx->needs_input_grad(1)) grad_w = at::mm(g.t(), x.view({rows, inputs}));
      return {grad_x, grad_w, grad_b};
    }
    if (ctx->needs_input_grad(0)) {
      grad_x = at::empty(x.sizes(), x.options());
      multiply(false, false, rows, inputs, outputs, g.data_ptr<float>(), w.data_ptr<float>(), 0.0f,
               grad_x.data_ptr<float>());
    }
    if (ctx->needs_input_grad(1)) {
      grad_w = at::empty({outputs, inputs}, w.options());
      multiply(true, false, outputs, inputs, rows, g.data_ptr<float>(), x.data_ptr<float>(), 0.0f,
               grad_w.data_ptr<float>());
    }
    return {grad_x, grad_w, grad_b};
  }
};

}  // namespace

at::Tensor linear_map(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias) {
  if (!takes_fast_path(x, weight, bias)) return at::linear(x, weight, bias);
  if (!at::GradMode::is_enabled() || !(x.requires_grad() || weight.requires_grad() ||
                                       (bias.defined() && bias.requires_grad())))
    return product(x.contiguous(), weight.contiguous(), bias);
  // LibTorch 1.13's custom functions take no undefined tensor: an empty one means no bias.
  return LinearProduct::apply(x, weight, bias.defined() ? bias : at::empty({0}, weight.options()));
}

bool use_onednn_products(bool on) { return onednn_enabled.exchange(on); }

bool onednn_products_available() { return onednn_sgemm() != nullptr; }

}  // namespace demea::nn
