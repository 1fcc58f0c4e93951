#pragma once
// Meshes from single depth maps or RGB images (paper Sec. 3.5, 5.1, 5.2) and depth tracking with
// temporal smoothing (supplement S.1), behind a plain C++ interface: LibTorch stays in engine/src/nn.
// An image-to-mesh bundle is an autoencoder bundle whose decoder was trained behind an image
// encoder, plus the encoder's tensors ("image_encoder.*") and metadata["image_encoder"].
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "demea/nn/model.hpp"
#include "demea/core/progress.hpp"
#include "demea/render/dataset_images.hpp"

namespace demea {

enum class Backbone { ResNet50, ResNet18 };
const char* backbone_name(Backbone backbone);        // "resnet50", "resnet18"
Backbone parse_backbone(const std::string& name);    // throws demea::Error naming the choices

struct ImageTrainOptions {
  std::string autoencoder;  // the trained autoencoder bundle whose decoder starts the training
  std::string images;       // an image set from render_dataset (demea data render)
  std::string data_dir;     // the dataset the images show; empty: the one images.json names
  render::Modality modality = render::Modality::Depth;  // must match the image set
  Backbone backbone = Backbone::ResNet50;
  int width = 64;  // channels of the first stage (ResNet's 64); 16 for small CPU demos
  int size = 256;  // network input in pixels (images are resampled bilinearly)
  render::DepthNormalisation depth_normalisation = render::DepthNormalisation::Range;
  // 0: the autoencoder's own settings (hyper-parameters stored in its bundle).
  int epochs = 0, batch_size = 0;
  double learning_rate = 0;
  unsigned long long seed = 1;
  long long max_samples = 0;  // 0: every training image
  bool resume = false;        // continue from OUT.ckpt
  std::string encoder_weights;  // optional safetensors file of initial encoder weights
  std::string device = "cpu";
};

struct ImageTrainReport {
  int epochs_run = 0, last_epoch = 0;
  double samples_per_second = 0;  // images per second in the optimisation steps
  int64_t parameters = 0;         // trainable numbers of encoder and decoder
  double final_train_loss = 0, final_val_error = 0;
  nlohmann::json test_errors;     // {"mean","std","median","max","rms","units","images"}
};

// Trains encoder and decoder together with the per-vertex L1 loss and Adam (the autoencoder's
// settings), writing the bundle `out`, its checkpoint checkpoint_path(out) and loss curve
// loss_curve_path(out) after every epoch, validating on the images of the dataset's validation
// samples and, at the end, measuring the error on the test images. Deterministic for a seed and
// thread count. Throws demea::Error naming the file for a mismatch between bundle, images and
// dataset, and Cancelled when progress asks to stop (the last epoch's checkpoint remains).
ImageTrainReport train_image_model(const std::string& out, const ImageTrainOptions& options,
                                   const Progress& progress = {});

class ImageModel {
 public:
  // Throws demea::Error(path, ...) for a file that is no bundle, or a bundle without image encoder.
  static std::unique_ptr<ImageModel> load(const std::string& path);
  ~ImageModel();
  ImageModel(const ImageModel&) = delete;
  ImageModel& operator=(const ImageModel&) = delete;

  const BundleInfo& info() const;  // info().image_encoder describes the encoder
  const MeshTemplate& mesh_template() const;
  render::Modality modality() const;
  int input_size() const;
  // BodyCrop: the bundle learnt S.6's normalised bodies (demea/reconstruct/body_normalisation.hpp),
  // and decode() returns a mesh centred and scaled to the template's spine length.
  render::DepthNormalisation depth_normalisation() const;
  int latent_size() const;

  // Latent codes of PNG images of the bundle's modality (16-bit depth in millimetres, or 8-bit
  // RGB), in one batch. Throws demea::Error naming the image that cannot be read.
  std::vector<std::vector<float>> encode_images(const std::vector<std::string>& paths) const;
  std::vector<float> encode_image(const std::string& path) const { return encode_images({path}).front(); }
  // The same for network input already prepared (render::load_network_input), one per image.
  std::vector<std::vector<float>> encode_inputs(const std::vector<std::vector<float>>& inputs) const;
  Vertices decode(const std::vector<float>& latent) const;  // in the dataset's units

 private:
  ImageModel();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace demea
