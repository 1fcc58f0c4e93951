#include "nn/network.hpp"

#include <ATen/ops/elu.h>
#include <torch/autograd.h>

#include "demea/core/error.hpp"
#include "nn/dense_product.hpp"

namespace demea::nn {

void GraphStackImpl::add_conv(const MeshTemplate& t, int level, int order, int in, int out, bool elu) {
  const auto name = "conv" + std::to_string(convs_.size());
  const auto& spirals = t.spirals.at(static_cast<size_t>(level));
  const auto& laplacian = t.laplacians.at(static_cast<size_t>(level));
  auto conv = register_module(name, GraphConv(spirals, laplacian, order, in, out));
  const bool after_pool = !steps_.empty() && steps_.back().kind == Step::Pool && !steps_.back().elu;
  if (fold_resampling_ && after_pool && conv->spiral()) {
    conv->spiral()->resample_input(last_pool_matrix_);
    unregister_module("pool" + std::to_string(pools_.size() - 1));  // the convolution does its work
    pools_.pop_back();
    steps_.pop_back();
  }
  convs_.push_back(conv);
  steps_.push_back({Step::Conv, static_cast<int>(convs_.size()) - 1, elu});
}

void GraphStackImpl::add_pool(const SparseMatrix& matrix) {
  const bool after_conv = !steps_.empty() && steps_.back().kind == Step::Conv;
  SpiralConv spiral = after_conv ? convs_[static_cast<size_t>(steps_.back().index)]->spiral() : nullptr;
  if (fold_resampling_ && spiral && spiral->keep_only_rows(matrix)) return;
  const auto name = "pool" + std::to_string(pools_.size());
  pools_.push_back(register_module(name, Pool(matrix)));
  last_pool_matrix_ = matrix;
  steps_.push_back({Step::Pool, static_cast<int>(pools_.size()) - 1, false});
}

at::Tensor GraphStackImpl::forward(at::Tensor x) {
  for (const auto& step : steps_) {
    x = step.kind == Step::Conv ? convs_[static_cast<size_t>(step.index)]->forward(x)
                                : pools_[static_cast<size_t>(step.index)]->forward(x);
    if (step.elu) x = at::elu_(x);  // in place: each layer's output is fresh and used once
  }
  return x;
}

at::Tensor per_vertex_l1(const at::Tensor& predicted, const at::Tensor& target) {
  return (predicted - target).abs().sum(-1).mean();
}

namespace {

// A decoder layer before construction, so that the last two convolutions can get their own order.
struct PlannedLayer {
  bool conv;
  int level;  // conv: the level it runs on; pool: the level it maps to
  int in, out;
  bool elu;
};

// The decoder of the convolutional models from the coarsest level, as a list of layers.
std::vector<PlannedLayer> plan_decoder(const NetworkConfig& c, int top, int graph_level, int outputs) {
  std::vector<PlannedLayer> plan;
  int width = c.decoder_widths[0];
  auto upsample_to = [&](int level) {
    plan.push_back({false, level, width, width, false});
    const int out = c.decoder_widths[static_cast<size_t>(top - level)];
    plan.push_back({true, level, width, out, true});
    width = out;
  };
  auto refine_at = [&](int level) {
    for (int i = 0; i < 2; ++i) plan.push_back({true, level, width, width, true});
  };
  const int refine_level = c.model == "mca" ? 0 : graph_level;
  const int final_level = c.model == "demea" ? graph_level : 0;
  for (int level = top - 1; level >= refine_level; --level) upsample_to(level);
  refine_at(refine_level);
  for (int level = refine_level - 1; level >= final_level; --level) upsample_to(level);
  plan.push_back({true, final_level, width, outputs, false});
  return plan;
}

}  // namespace

AutoencoderImpl::AutoencoderImpl(const MeshTemplate& t, const NetworkConfig& config,
                                 const Vertices& mean, double scale, bool fold_resampling)
    : config_(config.fitted_to_levels(t.hierarchy.num_levels())) {
  config_.validate();
  vertices_ = t.mesh.num_vertices();
  nodes_ = t.graph.num_nodes();
  if (mean.rows() != vertices_) throw Error("normalisation mean does not match the template");
  if (!(scale > 0) || !std::isfinite(scale)) throw Error("normalisation scale must be positive");
  mean_ = register_buffer("mean", to_tensor(mean));
  scale_ = register_buffer("scale", at::full({}, scale, at::kFloat));
  node_vertex_ = register_buffer(
      "node_vertex", at::from_blob(const_cast<int*>(t.graph.node_vertex.data()), {nodes_}, at::kInt).to(at::kLong));

  if (config_.uses_edl()) {
    output_channels_ = config_.variant == "edl" ? rotation_channels(config_.rotation) + 3 : 3;
    edl_ = register_module("edl", EmbeddedDeformation(t.mesh.V, t.graph, t.skinning));
  }
  const int in_size = static_cast<int>(vertices_) * 3;
  const int latent = config_.latent;
  const bool fully_connected = config_.model == "fca" || config_.model == "fced";
  if (fully_connected) {
    encoder_fc_ = register_module("encoder_fc", torch::nn::Linear(in_size, latent));
    const int out = config_.uses_edl() ? static_cast<int>(nodes_) * output_channels_ : in_size;
    decoder_fc_ = register_module("decoder_fc", torch::nn::Linear(latent, out));
    return;
  }

  const int top = t.hierarchy.num_levels() - 1;
  if (static_cast<int>(config_.encoder_widths.size()) != top ||
      static_cast<int>(config_.decoder_widths.size()) != top + 1)
    throw Error("the template has " + std::to_string(top + 1) + " hierarchy levels: give " +
                std::to_string(top) + " encoder widths and " + std::to_string(top + 1) +
                " decoder widths");
  if (t.graph_level < 1 || t.graph_level >= top) throw Error("graph level outside the hierarchy");
  const int spectral = config_.conv == "spectral" ? config_.chebyshev_order : 0;
  const int refine_order = config_.conv == "spectral" ? config_.refine_chebyshev_order : 0;

  encoder_ = register_module("encoder", GraphStack(fold_resampling));
  int width = 3;
  for (int level = 0; level < top; ++level) {
    const int out = config_.encoder_widths[static_cast<size_t>(level)];
    encoder_->add_conv(t, level, spectral, width, out, true);
    encoder_->add_pool(t.hierarchy.down[static_cast<size_t>(level)]);
    width = out;
  }
  top_size_ = t.hierarchy.levels[static_cast<size_t>(top)].num_vertices();
  encoder_fc_ = register_module("encoder_fc", torch::nn::Linear(top_size_ * width, latent));
  decoder_fc_ = register_module("decoder_fc",
                                torch::nn::Linear(latent, top_size_ * config_.decoder_widths[0]));

  const auto plan = plan_decoder(config_, top, t.graph_level, config_.uses_edl() ? output_channels_ : 3);
  int convs_left = 0;
  for (const auto& layer : plan) convs_left += layer.conv;
  decoder_ = register_module("decoder", GraphStack(fold_resampling));
  for (const auto& layer : plan) {
    if (!layer.conv) {
      decoder_->add_pool(t.hierarchy.up[static_cast<size_t>(layer.level)]);
      continue;
    }
    decoder_->add_conv(t, layer.level, convs_left-- <= 2 ? refine_order : spectral, layer.in,
                       layer.out, layer.elu);
  }
}

at::Tensor AutoencoderImpl::encode(const at::Tensor& vertices) {
  auto x = (vertices - mean_) / scale_;
  if (encoder_) x = encoder_->forward(x);
  return at::elu(linear_map(x.reshape({x.size(0), -1}), encoder_fc_->weight, encoder_fc_->bias));
}

at::Tensor AutoencoderImpl::decoder_raw(const at::Tensor& latent) {
  auto x = linear_map(latent, decoder_fc_->weight, decoder_fc_->bias);
  const int64_t rows = config_.uses_edl() ? nodes_ : vertices_;
  if (!decoder_) return x.view({latent.size(0), rows, -1});
  x = at::elu(x).view({latent.size(0), top_size_, -1});
  return decoder_->forward(x);
}

at::Tensor AutoencoderImpl::node_translations(const at::Tensor& raw) const {
  return raw.narrow(-1, output_channels_ - 3, 3) * scale_;
}

Decoded AutoencoderImpl::decode(const at::Tensor& latent, bool training) {
  auto raw = decoder_raw(latent);
  Decoded out;
  if (!config_.uses_edl()) {
    out.vertices = mean_ + raw * scale_;
    return out;
  }
  auto translations = node_translations(raw);
  out.nodes = edl_->deformed_nodes(translations);
  if (config_.variant == "gl" && training) return out;  // the graph loss needs no mesh
  auto rotations = config_.variant == "edl"
                       ? decoded_rotation(raw.narrow(-1, 0, rotation_channels(config_.rotation)), config_.rotation)
                       : edl_->local_procrustes(out.nodes);
  out.vertices = edl_->forward(rotations, translations);
  return out;
}

at::Tensor AutoencoderImpl::decode_nodes(const at::Tensor& latent) {
  if (!config_.uses_edl()) throw Error("model '" + config_.model + "' has no ED graph");
  return edl_->deformed_nodes(node_translations(decoder_raw(latent)));
}

at::Tensor AutoencoderImpl::handle_positions(const at::Tensor& latent, const at::Tensor& ids) {
  auto positions = config_.uses_edl() ? decode_nodes(latent) : decode(latent).vertices;
  return positions.index_select(1, ids);
}

at::Tensor AutoencoderImpl::handle_jacobian(const at::Tensor& latent, const at::Tensor& ids) {
  const int64_t outputs = 3 * ids.size(0), dims = latent.size(1);
  if (outputs <= dims) {
    // Reverse mode: the latent repeated once per output coordinate, each copy differentiated for
    // its own output: one batched backward pass instead of one pass per coordinate.
    auto z = latent.detach().expand({outputs, dims}).clone().requires_grad_(true);
    auto p = handle_positions(z, ids).reshape({outputs, outputs});
    return torch::autograd::grad({p.diagonal().sum()}, {z})[0];
  }
  // Forward mode by double backward, one copy per latent dimension: g_b = u_b^T J is linear in
  // u_b, so d g_b[b] / d u_b = J e_b, column b of the Jacobian. Cheaper than reverse mode when
  // there are more outputs than latent dimensions (all graph nodes pinned or targeted).
  auto z = latent.detach().expand({dims, dims}).clone().requires_grad_(true);
  auto p = handle_positions(z, ids).reshape({dims, outputs});
  auto u = at::zeros({dims, outputs}, p.options()).requires_grad_(true);
  auto g = torch::autograd::grad({p}, {z}, {u}, /*retain_graph=*/true, /*create_graph=*/true)[0];
  auto columns = torch::autograd::grad({g.diagonal().sum()}, {u})[0];  // [D, 3H], row b = J e_b
  return columns.t().contiguous();
}

at::Tensor AutoencoderImpl::loss(const Decoded& decoded, const at::Tensor& target) const {
  if (config_.variant == "gl" && config_.uses_edl())
    return per_vertex_l1(decoded.nodes, target.index_select(1, node_vertex_.to(at::kLong)));
  return per_vertex_l1(decoded.vertices, target);
}

}  // namespace demea::nn
