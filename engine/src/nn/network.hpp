#pragma once
// The autoencoders: DEMEA and the baselines CA, MCA, FCA, FCED with the EDL variants GL and LP.
#include <ATen/ATen.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include <vector>

#include "demea/template/template.hpp"
#include "demea/nn/training.hpp"
#include "nn/edl.hpp"
#include "nn/layers.hpp"

namespace demea::nn {

// What the decoder produced for a batch. vertices is always set; for EDL models nodes holds the
// deformed graph nodes g + t (used by the graph loss and by handle editing).
struct Decoded {
  at::Tensor vertices;  // [B, N, 3] in data units
  at::Tensor nodes;     // [B, L, 3] (EDL models only)
};

// Graph convolutions, poolings and ELUs run in order on a hierarchy. With fold_resampling, a
// selection after a spiral convolution and a resampling before one are folded into it (see
// SpiralConvImpl): the same function with fewer multiply-adds.
class GraphStackImpl : public torch::nn::Module {
 public:
  explicit GraphStackImpl(bool fold_resampling = true) : fold_resampling_(fold_resampling) {}
  struct Step {
    enum Kind { Conv, Pool } kind;
    int index;  // into convs_ or pools_
    bool elu;
  };
  void add_conv(const MeshTemplate& t, int level, int order, int in, int out, bool elu);
  void add_pool(const SparseMatrix& matrix);
  at::Tensor forward(at::Tensor x);

 private:
  std::vector<Step> steps_;
  std::vector<GraphConv> convs_;
  std::vector<Pool> pools_;
  SparseMatrix last_pool_matrix_;  // the matrix of pools_.back(), for folding into the next conv
  bool fold_resampling_;
};
TORCH_MODULE(GraphStack);

class AutoencoderImpl : public torch::nn::Module {
 public:
  // mean: per-vertex mean of the training set; scale: global std of the centred coordinates.
  // fold_resampling = false builds the layers literally, in the paper's order (tests compare the
  // two; the folded network is the same function, faster).
  AutoencoderImpl(const MeshTemplate& t, const NetworkConfig& config, const Vertices& mean,
                  double scale, bool fold_resampling = true);
  at::Tensor encode(const at::Tensor& vertices);  // [B, N, 3] data units -> [B, latent]
  Decoded decode(const at::Tensor& latent, bool training = false);
  // Deformed node positions only (EDL models): cheaper than decode, no EDL.
  at::Tensor decode_nodes(const at::Tensor& latent);

  // Positions of the given graph nodes (EDL models) or vertices (other models): ids [H] int64,
  // latent [B, D] -> [B, H, 3].
  at::Tensor handle_positions(const at::Tensor& latent, const at::Tensor& ids);
  // d handle_positions / d latent at one latent [1, D] -> [3H, D] (rows: handle-major, xyz).
  // Only the latent's gradient is computed, not the weights'. Batched reverse mode for 3H <= D,
  // batched forward mode (double backward) otherwise.
  at::Tensor handle_jacobian(const at::Tensor& latent, const at::Tensor& ids);

  // The training loss: per-vertex L1 on the mesh, or on the graph nodes for the GL variant.
  at::Tensor loss(const Decoded& decoded, const at::Tensor& target) const;

  const NetworkConfig& config() const { return config_; }
  EmbeddedDeformation& edl() { return edl_; }

 private:
  at::Tensor node_translations(const at::Tensor& raw) const;
  at::Tensor decoder_raw(const at::Tensor& latent);

  NetworkConfig config_;
  int64_t vertices_ = 0, nodes_ = 0, top_size_ = 0;
  int output_channels_ = 3;  // per node (EDL) or per vertex
  at::Tensor mean_, scale_, node_vertex_;
  GraphStack encoder_{nullptr}, decoder_{nullptr};
  torch::nn::Linear encoder_fc_{nullptr}, decoder_fc_{nullptr};
  EmbeddedDeformation edl_{nullptr};
};
TORCH_MODULE(Autoencoder);

// Per-vertex L1 loss of the paper (S.5): mean over vertices of |v - v*|_1, averaged over the batch.
at::Tensor per_vertex_l1(const at::Tensor& predicted, const at::Tensor& target);

}  // namespace demea::nn
