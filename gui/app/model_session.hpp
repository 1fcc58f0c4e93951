#pragma once
// ModelSession: the one place in Studio that talks to demea::Model (a trained .demea bundle).
// Thread-safe for concurrent const calls, so the decode worker and the UI share one session.
// Only built when the engine's model library is (DEMEA_STUDIO_WITH_MODEL).
#include <QString>
#include <memory>
#include <string>
#include <vector>

#include "demea/core/up_direction.hpp"
#include "demea/nn/model.hpp"
#include "demea/core/progress.hpp"
#include "demea/reconstruct/image_to_mesh.hpp"
#include <nlohmann/json.hpp>

namespace demea::studio {

class ModelSession {
 public:
  // Throws demea::Error(path, ...) for a file that is not a valid bundle.
  // An image-to-mesh bundle (info().image_encoder set) also gets its image encoder.
  static std::shared_ptr<ModelSession> open(const std::string& path);

  const std::string& path() const { return path_; }
  const BundleInfo& info() const { return model_->info(); }
  const LatentStats& stats() const { return model_->latent_stats(); }
  const MeshTemplate& meshTemplate() const { return model_->mesh_template(); }
  int latentSize() const { return model_->latent_size(); }
  bool hasGraph() const { return model_->has_ed_graph(); }
  // Which way the template faces (demea::detect_front_direction), found once when opened: the
  // search for its mirror plane is the dearest step of opening a bundle (0.1-0.4 s, measured).
  UpDirection front() const { return front_; }
  // The model itself, for the engine's editor (demea::edit::Editor), which the solve worker owns.
  const Model& model() const { return *model_; }

  Vertices decode(const std::vector<float>& z) const { return model_->decode(z); }
  std::vector<Vertices> decodeBatch(const std::vector<std::vector<float>>& zs) const {
    return model_->decode_batch(zs);
  }
  std::vector<float> encode(const Vertices& V) const { return model_->encode(V); }
  std::vector<std::vector<float>> encodeBatch(const std::vector<Vertices>& meshes) const {
    return model_->encode_batch(meshes);
  }
  Vertices deformedNodes(const std::vector<float>& z) const { return model_->deformed_nodes(z); }
  // Test-split error statistics of this bundle on the dataset in `data_dir` (demea::evaluate_model):
  // {"mean","std","median","max","rms","units","samples",...}. Throws Cancelled when cancelled.
  nlohmann::json evaluateTestSplit(const std::string& data_dir, const Progress& progress) const;
  // The image-to-mesh network of an image bundle (demea reconstruct / track), nullptr for a plain
  // autoencoder. Its decoder is this bundle's decoder, so decode() shows its reconstructions.
  const ImageModel* imageModel() const { return image_model_.get(); }
  // Mean latent of the training distribution.
  std::vector<float> meanLatent() const { return stats().mean; }
  // Display name: model kind, variant and latent size, e.g. "demea/edl z=32".
  QString displayName() const;

 private:
  std::string path_;
  std::unique_ptr<Model> model_;
  std::unique_ptr<ImageModel> image_model_;
  UpDirection front_;
};

}  // namespace demea::studio
