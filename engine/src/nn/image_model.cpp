// The image-to-mesh bundle and demea::ImageModel, the plain C++ face of it.
#include <c10/util/Exception.h>

#include "demea/core/error.hpp"
#include "demea/reconstruct/image_to_mesh.hpp"
#include "nn/image_bundle.hpp"

namespace demea {

const char* backbone_name(Backbone backbone) { return backbone == Backbone::ResNet50 ? "resnet50" : "resnet18"; }

Backbone parse_backbone(const std::string& name) {
  for (auto b : {Backbone::ResNet50, Backbone::ResNet18})
    if (name == backbone_name(b)) return b;
  throw Error("unknown backbone '" + name + "' (expected resnet50 or resnet18)");
}

namespace nn {

namespace {
constexpr const char* kEncoderPrefix = "image_encoder.";
}

ImageToMeshImpl::ImageToMeshImpl(ImageEncoder image_encoder, Autoencoder mesh_autoencoder) {
  encoder = register_module("image_encoder", image_encoder);
  autoencoder = register_module("autoencoder", mesh_autoencoder);
}

Decoded ImageToMeshImpl::forward(const at::Tensor& images, bool training) {
  return autoencoder->decode(encoder->forward(images), training);
}

nlohmann::json image_encoder_json(const ImageBundle& b) {
  nlohmann::json j = b.bundle.content.info.image_encoder.is_object() ? b.bundle.content.info.image_encoder
                                                                      : nlohmann::json::object();
  j["backbone"] = backbone_name(b.encoder_config.backbone);
  j["modality"] = render::modality_name(b.modality);
  j["channels"] = b.encoder_config.channels;
  j["width"] = b.encoder_config.width;
  j["size"] = b.size;
  j["latent"] = b.encoder_config.latent;
  j["depth_normalisation"] = render::depth_normalisation_name(b.depth_normalisation);
  return j;
}

TensorFile make_image_bundle_file(const ImageBundle& b) {
  BundleContent content = b.bundle.content;
  content.info.image_encoder = image_encoder_json(b);
  TensorFile file = make_bundle_file(content, b.bundle.mesh_template, b.network->autoencoder);
  put_encoder_state(*b.network->encoder, kEncoderPrefix, file);
  return file;
}

ImageBundle read_image_bundle_file(const TensorFile& file) {
  ImageBundle b;
  b.bundle = read_bundle_file(file);
  const nlohmann::json& j = b.bundle.content.info.image_encoder;
  if (!j.is_object())
    throw Error(file.source, "an autoencoder bundle without image encoder (train one with demea train-image)");
  try {
    b.encoder_config.backbone = parse_backbone(j.at("backbone").get<std::string>());
    b.modality = render::parse_modality(j.at("modality").get<std::string>());
    b.encoder_config.channels = render::modality_channels(b.modality);
    b.encoder_config.latent = b.bundle.content.network.latent;
    b.encoder_config.width = j.value("width", 64);  // bundles before the width option: ResNet's
    b.size = j.at("size").get<int>();
    b.depth_normalisation = render::parse_depth_normalisation(j.at("depth_normalisation").get<std::string>());
    if (j.at("latent").get<int>() != b.encoder_config.latent) throw Error("the encoder's latent size differs from the decoder's");
    if (b.size < 32 || b.size > 4096) throw Error("the input size must be between 32 and 4096 pixels");
    auto encoder = ImageEncoder(b.encoder_config);
    read_encoder_state(file, kEncoderPrefix, *encoder);
    b.network = ImageToMesh(encoder, b.bundle.network);
    b.network->eval();
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.source, std::string("malformed image encoder description: ") + e.what());
  } catch (const c10::Error& e) {
    throw Error(file.source, std::string("inconsistent image encoder: ") + e.what_without_backtrace());
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind(file.source, 0) == 0) throw;
    throw Error(file.source, what);
  }
  return b;
}

at::Tensor image_batch(const std::vector<std::vector<float>>& inputs, int channels, int size) {
  const auto per_image = static_cast<size_t>(channels) * static_cast<size_t>(size) * static_cast<size_t>(size);
  auto batch = at::empty({static_cast<int64_t>(inputs.size()), channels, size, size}, at::kFloat);
  for (size_t i = 0; i < inputs.size(); ++i) {
    if (inputs[i].size() != per_image)
      throw Error("image input " + std::to_string(i) + " has " + std::to_string(inputs[i].size()) + " values, the network takes " +
                  std::to_string(per_image));
    std::copy(inputs[i].begin(), inputs[i].end(), batch.data_ptr<float>() + static_cast<int64_t>(i * per_image));
  }
  return batch;
}

}  // namespace nn

struct ImageModel::Impl {
  nn::ImageBundle bundle;
  std::string path;
};

ImageModel::ImageModel() : impl_(std::make_unique<Impl>()) {}
ImageModel::~ImageModel() = default;

std::unique_ptr<ImageModel> ImageModel::load(const std::string& path) {
  std::unique_ptr<ImageModel> model(new ImageModel());
  model->impl_->bundle = nn::read_image_bundle_file(TensorFile::load(path));
  model->impl_->path = path;
  return model;
}

const BundleInfo& ImageModel::info() const { return impl_->bundle.bundle.content.info; }
const MeshTemplate& ImageModel::mesh_template() const { return impl_->bundle.bundle.mesh_template; }
render::Modality ImageModel::modality() const { return impl_->bundle.modality; }
int ImageModel::input_size() const { return impl_->bundle.size; }
render::DepthNormalisation ImageModel::depth_normalisation() const { return impl_->bundle.depth_normalisation; }
int ImageModel::latent_size() const { return impl_->bundle.encoder_config.latent; }

std::vector<std::vector<float>> ImageModel::encode_images(const std::vector<std::string>& paths) const {
  std::vector<std::vector<float>> inputs;
  for (const auto& path : paths)
    inputs.push_back(render::load_network_input(path, modality(), input_size(), impl_->bundle.depth_normalisation));
  return encode_inputs(inputs);
}

std::vector<std::vector<float>> ImageModel::encode_inputs(const std::vector<std::vector<float>>& inputs) const {
  if (inputs.empty()) return {};
  at::NoGradGuard no_grad;
  auto& network = *impl_->bundle.network;
  const auto z = network.encoder->forward(nn::image_batch(inputs, impl_->bundle.encoder_config.channels, input_size())).contiguous();
  std::vector<std::vector<float>> latents;
  for (int64_t b = 0; b < z.size(0); ++b) latents.emplace_back(z[b].data_ptr<float>(), z[b].data_ptr<float>() + z.size(1));
  return latents;
}

Vertices ImageModel::decode(const std::vector<float>& latent) const {
  if (static_cast<int>(latent.size()) != latent_size())
    throw Error(impl_->path, "latent has " + std::to_string(latent.size()) + " values, the model expects " + std::to_string(latent_size()));
  at::NoGradGuard no_grad;
  auto z = at::tensor(latent, at::kFloat).view({1, latent_size()});
  return nn::to_vertices(impl_->bundle.network->autoencoder->decode(z).vertices[0]);
}

}  // namespace demea
