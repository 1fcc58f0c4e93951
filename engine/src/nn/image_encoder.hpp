#pragma once
// Image encoders of the image/depth-to-mesh networks (paper Sec. 3.6 and supplement S.4): a
// pre-activation ResNet (He et al. 2016, "Identity mappings in deep residual networks"), 50 layers
// as in the paper or 18 for CPU-sized demos, then two convolutions with ELU, global average
// pooling and a fully connected layer with ELU to the latent.
#include <ATen/ATen.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include <string>
#include <vector>

#include "demea/reconstruct/image_to_mesh.hpp"
#include "demea/io/tensor_file.hpp"

namespace demea::nn {

struct ImageEncoderConfig {
  Backbone backbone = Backbone::ResNet50;
  int channels = 1;  // 1 (depth) or 3 (RGB)
  int latent = 32;
  // Channels of the stem and the first stage (ResNet's 64); the stages double it. Narrower encoders
  // (16) keep a CPU demo bundle under a few MB and train about 10x faster.
  int width = 64;
};

// One pre-activation residual block: BN-ReLU before every convolution, a 1x1 projection of the
// pre-activated input as the shortcut where the shape changes. Bottleneck (1x1, 3x3, 1x1 with 4x
// expansion, ResNet-50) or basic (3x3, 3x3, ResNet-18); the stride sits in the block's 3x3
// convolution, as in the original ResNet v2 (Keras' ResNet50V2 moves it to the stage's last block).
class PreActBlockImpl : public torch::nn::Module {
 public:
  PreActBlockImpl(int in, int planes, int stride, bool bottleneck);
  at::Tensor forward(const at::Tensor& x);
  int out_channels() const { return out_; }

 private:
  int out_;
  std::vector<torch::nn::BatchNorm2d> norms_;
  std::vector<torch::nn::Conv2d> convs_;
  torch::nn::Conv2d shortcut_{nullptr};
};
TORCH_MODULE(PreActBlock);

class ImageEncoderImpl : public torch::nn::Module {
 public:
  explicit ImageEncoderImpl(const ImageEncoderConfig& config);
  // [B, channels, H, W] -> [B, latent]; H and W at least 32.
  at::Tensor forward(const at::Tensor& images);
  const ImageEncoderConfig& config() const { return config_; }

 private:
  ImageEncoderConfig config_;
  torch::nn::Conv2d stem_{nullptr}, extra1_{nullptr}, extra2_{nullptr};
  std::vector<PreActBlock> blocks_;
  torch::nn::Linear fc_{nullptr};
};
TORCH_MODULE(ImageEncoder);

// The encoder's parameters and batch-norm statistics as TensorFile tensors named prefix + the
// module's own names ("stem.weight", "block3.conv1.weight", "block3.norm0.running_mean", ...).
void put_encoder_state(const ImageEncoderImpl& encoder, const std::string& prefix, TensorFile& file);
// Reads every tensor put_encoder_state wrote; throws demea::Error(file.source, ...) for a missing
// tensor, a wrong shape or a non-finite value.
void read_encoder_state(const TensorFile& file, const std::string& prefix, ImageEncoderImpl& encoder);
// Initial weights from a user's safetensors file holding some of the encoder's tensors under its
// own names (optionally prefixed "image_encoder."), for example converted ImageNet weights. A
// 3-channel stem loads into a 1-channel encoder summed over the colour channels. Returns the number
// of tensors loaded; throws demea::Error(path, ...) for a name the encoder lacks or a wrong shape.
int load_encoder_weights(const std::string& path, ImageEncoderImpl& encoder);

}  // namespace demea::nn
