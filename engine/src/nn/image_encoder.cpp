#include "nn/image_encoder.hpp"

#include <c10/util/Exception.h>
#include <torch/nn/functional/activation.h>
#include <torch/nn/functional/pooling.h>

#include <algorithm>
#include <cmath>

#include "demea/core/error.hpp"

namespace demea::nn {

namespace {

namespace F = torch::nn::functional;

torch::nn::Conv2d conv(int in, int out, int kernel, int stride) {
  return torch::nn::Conv2d(
      torch::nn::Conv2dOptions(in, out, kernel).stride(stride).padding(kernel / 2).bias(false));
}

struct StageLayout {
  std::vector<int> blocks;  // per stage, widths w, 2w, 4w, 8w
  bool bottleneck;
};

StageLayout stage_layout(Backbone backbone) {
  if (backbone == Backbone::ResNet50) return {{3, 4, 6, 3}, true};
  return {{2, 2, 2, 2}, false};
}

// The trainable and running tensors put_encoder_state stores: parameters and batch-norm buffers
// except the step counters (PyTorch's default momentum never reads them).
std::vector<std::pair<std::string, at::Tensor>> encoder_state(const torch::nn::Module& encoder) {
  std::vector<std::pair<std::string, at::Tensor>> state;
  for (const auto& item : encoder.named_parameters()) state.emplace_back(item.key(), item.value());
  for (const auto& item : encoder.named_buffers())
    if (item.key().find("num_batches_tracked") == std::string::npos) state.emplace_back(item.key(), item.value());
  return state;
}

}  // namespace


PreActBlockImpl::PreActBlockImpl(int in, int planes, int stride, bool bottleneck)
    : out_(bottleneck ? 4 * planes : planes) {
  const std::vector<std::pair<int, int>> shapes =
      bottleneck ? std::vector<std::pair<int, int>>{{in, planes}, {planes, planes}, {planes, out_}}
                 : std::vector<std::pair<int, int>>{{in, planes}, {planes, planes}};
  for (size_t i = 0; i < shapes.size(); ++i) {
    const int kernel = bottleneck && i != 1 ? 1 : 3;
    const int step = (bottleneck ? i == 1 : i == 0) ? stride : 1;
    norms_.push_back(register_module("norm" + std::to_string(i), torch::nn::BatchNorm2d(shapes[i].first)));
    convs_.push_back(register_module("conv" + std::to_string(i), conv(shapes[i].first, shapes[i].second, kernel, step)));
  }
  if (stride != 1 || in != out_) shortcut_ = register_module("shortcut", conv(in, out_, 1, stride));
}

at::Tensor PreActBlockImpl::forward(const at::Tensor& x) {
  const at::Tensor activated = at::relu(norms_[0]->forward(x));
  const at::Tensor shortcut = shortcut_ ? shortcut_->forward(activated) : x;
  at::Tensor y = convs_[0]->forward(activated);
  for (size_t i = 1; i < convs_.size(); ++i) y = convs_[i]->forward(at::relu(norms_[i]->forward(y)));
  return y + shortcut;
}

ImageEncoderImpl::ImageEncoderImpl(const ImageEncoderConfig& config) : config_(config) {
  if (config.channels != 1 && config.channels != 3) throw Error("an image encoder takes 1 or 3 channels");
  if (config.latent < 1) throw Error("the latent size must be at least 1");
  if (config.width < 8 || config.width > 256 || config.width % 8 != 0)
    throw Error("the encoder width must be a multiple of 8 between 8 and 256");
  // The paper's own first convolution, without activation (S.4), replaces ResNet's, then its pooling.
  stem_ = register_module("stem", torch::nn::Conv2d(torch::nn::Conv2dOptions(config.channels, config.width, 7).stride(2).padding(3)));
  const StageLayout layout = stage_layout(config.backbone);
  int channels = config.width, index = 0;
  for (size_t stage = 0; stage < layout.blocks.size(); ++stage) {
    const int planes = config.width << stage;
    for (int b = 0; b < layout.blocks[stage]; ++b) {
      const int stride = stage > 0 && b == 0 ? 2 : 1;
      blocks_.push_back(register_module("block" + std::to_string(index++), PreActBlock(channels, planes, stride, layout.bottleneck)));
      channels = blocks_.back()->out_channels();
    }
  }
  // ResNet's final non-convolutional layers (post-activation, pooling, classifier) are removed;
  // the paper's two extra convolutions (widths unstated: a quarter and an eighth of the backbone's
  // 2048 or 512 channels, and the second at least the latent size so that a narrow encoder does
  // not squeeze the code) follow, each with ELU.
  const int extra_width = std::max(channels / 8, config.latent);
  extra1_ = register_module("extra1", torch::nn::Conv2d(torch::nn::Conv2dOptions(channels, channels / 4, 3).padding(1)));
  extra2_ = register_module("extra2", torch::nn::Conv2d(torch::nn::Conv2dOptions(channels / 4, extra_width, 3).padding(1)));
  fc_ = register_module("fc", torch::nn::Linear(extra_width, config.latent));
}

at::Tensor ImageEncoderImpl::forward(const at::Tensor& images) {
  TORCH_CHECK(images.dim() == 4 && images.size(1) == config_.channels, "image encoder input must be [B, ",
              config_.channels, ", H, W]");
  at::Tensor x = F::max_pool2d(stem_->forward(images), F::MaxPool2dFuncOptions(3).stride(2).padding(1));
  for (auto& block : blocks_) x = block->forward(x);
  x = at::elu(extra2_->forward(at::elu(extra1_->forward(x))));
  return at::elu(fc_->forward(x.mean({2, 3})));
}

void put_encoder_state(const ImageEncoderImpl& encoder, const std::string& prefix, TensorFile& file) {
  for (const auto& [name, value] : encoder_state(encoder)) {
    auto t = value.detach().cpu().to(at::kFloat).contiguous();
    file.put_floats(prefix + name, std::vector<float>(t.data_ptr<float>(), t.data_ptr<float>() + t.numel()), t.sizes().vec());
  }
}

void read_encoder_state(const TensorFile& file, const std::string& prefix, ImageEncoderImpl& encoder) {
  at::NoGradGuard no_grad;
  for (auto& [name, value] : encoder_state(encoder)) {
    const std::string stored_name = prefix + name;
    const Tensor& stored = file.get(stored_name);
    if (stored.dtype != DType::F32 || stored.shape != value.sizes().vec())
      throw Error(file.source, "tensor " + stored_name + " has the wrong type or shape for this encoder");
    auto values = file.get_floats(stored_name);
    for (float v : values)
      if (!std::isfinite(v)) throw Error(file.source, "tensor " + stored_name + " holds a non-finite value");
    value.copy_(at::from_blob(values.data(), value.sizes(), at::kFloat));
  }
}

int load_encoder_weights(const std::string& path, ImageEncoderImpl& encoder) {
  const TensorFile file = TensorFile::load(path);
  auto state = encoder_state(encoder);
  at::NoGradGuard no_grad;
  int loaded = 0;
  for (const auto& [stored_name, stored] : file.tensors()) {
    std::string name = stored_name;
    if (name.rfind("image_encoder.", 0) == 0) name = name.substr(14);
    auto found = std::find_if(state.begin(), state.end(), [&](const auto& item) { return item.first == name; });
    if (found == state.end())
      throw Error(path, "tensor " + stored_name + " is not part of the " + std::string(backbone_name(encoder.config().backbone)) +
                            " encoder (its names are listed in docs/reconstruction.md)");
    if (stored.dtype != DType::F32) throw Error(path, "tensor " + stored_name + " is not F32");
    auto values = at::tensor(file.get_floats(stored_name), at::kFloat).view(stored.shape);
    if (!at::isfinite(values).all().item<bool>()) throw Error(path, "tensor " + stored_name + " holds a non-finite value");
    at::Tensor& target = found->second;
    const bool colour_stem_into_depth = name == "stem.weight" && values.dim() == 4 && values.size(1) == 3 && target.size(1) == 1;
    if (colour_stem_into_depth) values = values.sum(1, true);
    if (values.sizes() != target.sizes())
      throw Error(path, "tensor " + stored_name + " has the wrong shape for the " +
                            std::string(backbone_name(encoder.config().backbone)) + " encoder");
    target.copy_(values);
    ++loaded;
  }
  return loaded;
}

}  // namespace demea::nn
