#pragma once
// The embedded deformation layer (paper Sec. 3.2) and local Procrustes rotations (Sec. 4.2).
#include <ATen/ATen.h>
#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>

#include "demea/template/ed_graph.hpp"
#include "demea/geometry/skinning.hpp"
#include "demea/nn/training.hpp"
#include "nn/sparse_operator.hpp"

namespace demea::nn {

// Rotation matrices from Euler angles (a, b, c) in radians: R = Rz(c) Ry(b) Rx(a), i.e. first
// about x by a, then about y by b, then about z by c (fixed axes). angles [..., 3] -> [..., 3, 3].
at::Tensor euler_to_rotation(const at::Tensor& angles);
// [..., 4] -> [..., 3, 3]: (1, 0, 0, 0) + raw, normalised, as a unit quaternion (w, x, y, z).
at::Tensor quaternion_to_rotation(const at::Tensor& raw);
// [..., 6] -> [..., 3, 3]: columns b1, b2, b3 from Gram-Schmidt of a1 = (1, 0, 0) + raw[0:3] and
// a2 = (0, 1, 0) + raw[3:6] (Zhou et al. 2019).
at::Tensor six_d_to_rotation(const at::Tensor& raw);
// The decoder's rotation outputs [..., rotation_channels(r)] as matrices [..., 3, 3].
at::Tensor decoded_rotation(const at::Tensor& raw, Rotation rotation);

// vertex p -> sum_l w_l (R_l (p - g_l) + g_l + t_l). Since the weights sum to 1 this equals
// p + sum_l w_l A_l (p, 1) with A_l = [R_l - I | t_l - (R_l - I) g_l] (3 x 4), which is linear in
// the 12 numbers of A_l per node: the layer blends them with one sparse product, M = W A (W the
// N x L skinning weights, 12 contiguous numbers per row), then applies each vertex's M_i to its
// (p, 1). Measured reason for this form over C Q with C = w (p - g, 1): the same multiply-adds,
// but 12 contiguous features vectorise where 3 did not, 3.5x faster for the 6890-vertex layer.
// Identity parameters give A = 0 and hence the template exactly.
// The per-vertex affine map p + M [p; 1] (M: [B, V, 12] row-major 3 x 4) and its gradient in M,
// from LibTorch operations: what the EDL runs for tensors off the CPU (CUDA); the CPU has its own
// kernel. Public so that tests compare the two on the CPU.
at::Tensor affine_per_vertex_any_device(const at::Tensor& m, const at::Tensor& p);
at::Tensor affine_per_vertex_backward_any_device(const at::Tensor& grad, const at::Tensor& p);

class EmbeddedDeformationImpl : public torch::nn::Module {
 public:
  EmbeddedDeformationImpl(const Vertices& template_vertices, const EDGraph& graph,
                          const Skinning& skinning);
  // rotations [B, L, 3, 3], translations [B, L, 3] -> deformed vertices [B, N, 3].
  at::Tensor forward(const at::Tensor& rotations, const at::Tensor& translations);
  // Deformed node positions g_l + t_l: [B, L, 3].
  at::Tensor deformed_nodes(const at::Tensor& translations) const;
  // Per node the rotation that best maps its template 1-ring offsets (g_m - g_l) onto the given
  // ones (x_m - x_l) in the least-squares sense (Kabsch, det = +1). No gradient flows through it.
  // Nodes without neighbours get the identity. nodes [B, L, 3] -> [B, L, 3, 3].
  at::Tensor local_procrustes(const at::Tensor& nodes) const;

  int64_t num_nodes() const { return nodes_.size(0); }
  const at::Tensor& node_positions() const { return nodes_; }

 private:
  // The 12 numbers of A_l per node (see above): rotations [B, L, 3, 3], translations [B, L, 3] ->
  // [B, L, 12]; one CPU loop when no gradient is recorded.
  at::Tensor node_maps(const at::Tensor& rotations, const at::Tensor& translations) const;

  SparseOperator weights_;  // W, [N, L]
  at::Tensor template_;   // [N, 3]
  at::Tensor nodes_;      // g, [L, 3]
  at::Tensor edge_from_, edge_to_;  // directed graph edges, both directions
  at::Tensor isolated_;   // [L] bool
};
TORCH_MODULE(EmbeddedDeformation);

}  // namespace demea::nn
