#pragma once
// The dense products of the networks' linear layers (private to demea_nn).
#include <ATen/ATen.h>

namespace demea::nn {

// y = x W^T + b: x [..., K], weight [N, K], bias [N] or undefined -> [..., N]. Differentiable in
// all three, twice too (Model::handle_jacobian's forward mode). Float tensors on the CPU go through
// oneDNN's sgemm when the process has it; anything else, or with the fast path switched off,
// through LibTorch's linear.
at::Tensor linear_map(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias = {});

// Switches the oneDNN path on or off for the whole process (on by default where available), so
// that tests and benchmarks compare the two; returns the previous setting.
bool use_onednn_products(bool on);
// Whether linear_map can use oneDNN in this process (LibTorch loaded it and exports dnnl_sgemm).
bool onednn_products_available();

}  // namespace demea::nn
