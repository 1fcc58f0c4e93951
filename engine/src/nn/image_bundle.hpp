#pragma once
// Image-to-mesh networks as trained and stored: an image encoder in front of an autoencoder's
// decoder, and their bundle (an autoencoder bundle plus "image_encoder.*" tensors and
// metadata["image_encoder"]).
#include <string>

#include "nn/bundle.hpp"
#include "nn/image_encoder.hpp"

namespace demea::nn {

// Encoder and autoencoder as one module, so that Adam and checkpoints see every parameter.
class ImageToMeshImpl : public torch::nn::Module {
 public:
  ImageToMeshImpl(ImageEncoder encoder, Autoencoder autoencoder);
  Decoded forward(const at::Tensor& images, bool training = false);
  ImageEncoder encoder{nullptr};
  Autoencoder autoencoder{nullptr};
};
TORCH_MODULE(ImageToMesh);

struct ImageBundle {
  LoadedBundle bundle;  // bundle.content.info.image_encoder describes the encoder
  ImageEncoderConfig encoder_config;
  render::Modality modality = render::Modality::Depth;
  int size = 256;
  render::DepthNormalisation depth_normalisation = render::DepthNormalisation::Range;
  ImageToMesh network{nullptr};
};

// The encoder's description stored in metadata["image_encoder"] (training curve and errors are
// added by the trainer).
nlohmann::json image_encoder_json(const ImageBundle& b);

TensorFile make_image_bundle_file(const ImageBundle& b);
// Throws demea::Error(file.source, ...) for an autoencoder bundle without image encoder and for a
// malformed encoder description or tensor.
ImageBundle read_image_bundle_file(const TensorFile& file);

// The images' pixels as one batch [B, channels, size, size] for the network.
at::Tensor image_batch(const std::vector<std::vector<float>>& inputs, int channels, int size);

}  // namespace demea::nn
