// Image encoders (ResNet-50 v2 and ResNet-18 v2 with the paper's extra layers), their weight files
// and bundles, and depth-to-mesh training end to end on a tiny dataset.
#include <gtest/gtest.h>
#include <torch/utils.h>

#include <cmath>
#include <filesystem>

#include "demea/core/error.hpp"
#include "demea/geometry/metrics.hpp"
#include "demea/reconstruct/body_normalisation.hpp"
#include "demea/reconstruct/image_to_mesh.hpp"
#include "demea/nn/training.hpp"
#include "nn/image_bundle.hpp"
#include "nn/training_steps.hpp"
#include "small_training.hpp"
#include "tiny_trained_bundle.hpp"

namespace {

using namespace demea;
using demea::testing::TempDir;

nn::ImageToMesh small_image_model(Backbone backbone, int channels, int width = 64) {
  torch::manual_seed(3);
  const auto& t = demea::testing::small_template();
  const NetworkConfig config = demea::testing::small_config("demea");
  nn::Autoencoder autoencoder(t, config, t.mesh.V, 1.0);
  nn::ImageEncoder encoder(nn::ImageEncoderConfig{backbone, channels, config.latent, width});
  return nn::ImageToMesh(encoder, autoencoder);
}

// A batch of 2 images of 64 x 64 and two target shapes; three Adam steps on it.
void expect_training_step_lowers_loss(Backbone backbone, int channels) {
  auto model = small_image_model(backbone, channels);
  model->train();
  torch::manual_seed(4);
  const auto images = at::randn({2, channels, 64, 64});
  const auto targets = at::stack({nn::to_tensor(demea::testing::shape(1)), nn::to_tensor(demea::testing::shape(4))});
  nn::AdamState adam(*model);
  nn::AdamSettings settings;
  settings.learning_rate = 1e-3;
  std::vector<double> losses;
  for (int step = 0; step < 3; ++step) {
    auto loss = model->autoencoder->loss(model->forward(images, true), targets);
    model->zero_grad();
    loss.backward();
    if (step == 0) {
      for (const auto& name : {"stem.weight", "block0.conv0.weight", "extra2.weight", "fc.weight"}) {
        const auto& grad = model->encoder->named_parameters()[name].grad();
        ASSERT_TRUE(grad.defined()) << name;
        EXPECT_TRUE(at::isfinite(grad).all().item<bool>()) << name;
        EXPECT_GT(grad.abs().sum().item<double>(), 0.0) << name;
      }
    }
    adam.step(*model, settings);
    losses.push_back(loss.item<double>());
  }
  EXPECT_LT(losses.back(), losses.front()) << losses[0] << " " << losses[1] << " " << losses[2];
}

TEST(ImageEncoder, ResNet50TrainingStepHasFiniteGradientsAndLowersTheLoss) {
  expect_training_step_lowers_loss(Backbone::ResNet50, 1);
}

TEST(ImageEncoder, ResNet18TrainingStepOnRgbHasFiniteGradientsAndLowersTheLoss) {
  expect_training_step_lowers_loss(Backbone::ResNet18, 3);
}

TEST(ImageEncoder, ResNet50HasTheBottleneckLayoutAndMapsToTheLatent) {
  nn::ImageEncoder encoder(nn::ImageEncoderConfig{Backbone::ResNet50, 1, 8});
  encoder->eval();
  // 3 + 4 + 6 + 3 bottleneck blocks; the last ends with 2048 channels.
  const auto params = encoder->named_parameters();
  EXPECT_TRUE(params.contains("block15.conv2.weight"));
  EXPECT_FALSE(params.contains("block16.conv0.weight"));
  EXPECT_EQ(params["block15.conv2.weight"].size(0), 2048);
  EXPECT_EQ(params["extra1.weight"].size(0), 512);
  EXPECT_EQ(params["extra2.weight"].size(0), 256);
  at::NoGradGuard no_grad;
  const auto z = encoder->forward(at::randn({3, 1, 64, 64}));
  EXPECT_EQ(z.sizes(), (std::vector<int64_t>{3, 8}));
  EXPECT_GE(z.min().item<float>(), -1.0f);  // ELU
}

TEST(ImageEncoder, NarrowResNet18DoublesItsWidthPerStageAndKeepsTheLatentWide) {
  nn::ImageEncoder encoder(nn::ImageEncoderConfig{Backbone::ResNet18, 1, 32, 16});
  const auto params = encoder->named_parameters();
  EXPECT_EQ(params["stem.weight"].size(0), 16);
  EXPECT_EQ(params["block7.conv1.weight"].size(0), 128);  // 16, 32, 64, 128
  EXPECT_EQ(params["extra1.weight"].size(0), 32);
  EXPECT_EQ(params["extra2.weight"].size(0), 32);  // 128 / 8 = 16 would be narrower than the latent
  EXPECT_EQ(params["fc.weight"].sizes(), (std::vector<int64_t>{32, 32}));
  int64_t numbers = 0;
  for (const auto& p : params) numbers += p.value().numel();
  EXPECT_LT(numbers, 1'000'000);  // under 4 MB of float32, for a small demo bundle
  EXPECT_THROW(nn::ImageEncoder(nn::ImageEncoderConfig{Backbone::ResNet18, 1, 32, 12}), Error);
}

TEST(ImageEncoder, WeightFilesLoadByNameAndAColourStemLoadsIntoADepthEncoder) {
  TempDir dir;
  nn::ImageEncoder colour(nn::ImageEncoderConfig{Backbone::ResNet18, 3, 4});
  TensorFile file;
  nn::put_encoder_state(*colour, "image_encoder.", file);
  file.save(dir / "weights.safetensors");
  nn::ImageEncoder depth(nn::ImageEncoderConfig{Backbone::ResNet18, 1, 4});
  const int loaded = nn::load_encoder_weights(dir / "weights.safetensors", *depth);
  EXPECT_EQ(loaded, static_cast<int>(file.tensors().size()));
  at::NoGradGuard no_grad;
  const auto summed = colour->named_parameters()["stem.weight"].sum(1, true);
  EXPECT_TRUE(at::allclose(depth->named_parameters()["stem.weight"], summed));
  EXPECT_TRUE(at::equal(depth->named_parameters()["fc.weight"], colour->named_parameters()["fc.weight"]));
  // A name the encoder lacks is refused, naming the file and the tensor.
  TensorFile wrong;
  wrong.put_floats("head.weight", {1.0f}, {1});
  wrong.save(dir / "wrong.safetensors");
  try {
    nn::load_encoder_weights(dir / "wrong.safetensors", *depth);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("wrong.safetensors: tensor head.weight is not part of the resnet18 encoder"),
              std::string::npos) << e.what();
  }
  // ResNet-18 weights do not fit ResNet-50.
  nn::ImageEncoder deep(nn::ImageEncoderConfig{Backbone::ResNet50, 3, 4});
  EXPECT_THROW(nn::load_encoder_weights(dir / "weights.safetensors", *deep), Error);
}

TEST(ImageEncoder, BundleRoundTripGivesTheSameNetwork) {
  TempDir dir;
  nn::ImageBundle b;
  auto model = small_image_model(Backbone::ResNet18, 1, 16);
  b.bundle.network = model->autoencoder;
  b.bundle.mesh_template = demea::testing::small_template();
  b.bundle.content.network = demea::testing::small_config("demea");
  b.bundle.content.normalisation.mean = b.bundle.mesh_template.mesh.V;
  b.bundle.content.info.units = "m";
  b.encoder_config = {Backbone::ResNet18, 1, 4, 16};
  b.size = 64;
  b.network = model;
  model->eval();
  nn::make_image_bundle_file(b).save(dir / "d2m.demea");
  auto back = nn::read_image_bundle_file(TensorFile::load(dir / "d2m.demea"));
  EXPECT_EQ(back.size, 64);
  EXPECT_EQ(back.encoder_config.backbone, Backbone::ResNet18);
  EXPECT_EQ(back.encoder_config.width, 16);
  at::NoGradGuard no_grad;
  const auto images = at::randn({2, 1, 64, 64});
  EXPECT_TRUE(at::allclose(back.network->forward(images).vertices, model->forward(images).vertices));
  // The autoencoder alone is no image-to-mesh bundle.
  nn::make_bundle_file(b.bundle.content, b.bundle.mesh_template, b.bundle.network).save(dir / "ae.demea");
  EXPECT_THROW(ImageModel::load(dir / "ae.demea"), Error);
}

TEST(ImageTraining, DepthToMeshTrainsResumesAndReconstructsOnATinyDataset) {
  TempDir dir;
  const std::string data = dir / "data", ae = dir / "ae.demea";
  demea::testing::train_tiny_bundle(data, ae);
  render::RenderOptions render_options;
  render_options.sampling.size = 32;
  render::render_dataset(data, dir / "images", render_options);

  ImageTrainOptions options;
  options.autoencoder = ae;
  options.images = dir / "images";
  options.backbone = Backbone::ResNet18;
  options.size = 32;
  options.epochs = 1;
  const std::string out = dir / "d2m.demea";
  const ImageTrainReport first = train_image_model(out, options);
  EXPECT_EQ(first.epochs_run, 1);
  EXPECT_TRUE(std::isfinite(first.final_val_error));
  EXPECT_EQ(first.test_errors["images"].get<int>(), 4);
  EXPECT_GT(first.samples_per_second, 0);
  options.epochs = 2;
  options.resume = true;
  const ImageTrainReport second = train_image_model(out, options);
  EXPECT_EQ(second.epochs_run, 1);  // only epoch 2

  const auto model = ImageModel::load(out);
  EXPECT_EQ(model->info().image_encoder["training_curve"].size(), 2u);
  EXPECT_EQ(model->input_size(), 32);
  const auto latent = model->encode_image(dir / "images/test/000000_00.png");
  EXPECT_EQ(latent.size(), 4u);
  const Vertices mesh = model->decode(latent);
  EXPECT_EQ(mesh.rows(), model->mesh_template().mesh.num_vertices());
  EXPECT_TRUE(mesh.allFinite());

  // A checkpoint of another backbone is not continued.
  options.backbone = Backbone::ResNet50;
  options.epochs = 3;
  EXPECT_THROW(train_image_model(out, options), Error);
}

// The tiny dataset's caps as the spine: vertices above z = 0.8 and below z = -0.8 of the template.
void add_spine_regions(const std::string& data_dir) {
  const Dataset data = Dataset::open(data_dir);
  DatasetMeta meta = data.meta();
  for (int v = 0; v < data.template_mesh().num_vertices(); ++v) {
    if (data.template_mesh().V(v, 2) > 0.8) meta.regions["spine_top"].push_back(v);
    if (data.template_mesh().V(v, 2) < -0.8) meta.regions["spine_bottom"].push_back(v);
  }
  write_dataset_files(data_dir, data.template_mesh(), meta);
}

TEST(BodyNormalisation, CentresAndRescalesToTheTemplatesSpineLength) {
  TempDir dir;
  demea::testing::train_tiny_bundle(dir / "data", dir / "ae.demea");
  EXPECT_THROW(spine_landmarks(Dataset::open(dir / "data")), Error);  // no spine regions yet
  add_spine_regions(dir / "data");
  const Dataset data = Dataset::open(dir / "data");
  const SpineLandmarks spine = spine_landmarks(data);
  const Vertices& T = data.template_mesh().V;
  EXPECT_NEAR(spine.template_length, spine_length(T, spine), 1e-12);
  EXPECT_GT(spine.template_length, 1.5);  // cap to cap of a unit sphere
  // Three times larger and moved: normalised back onto the centred template.
  const Vertices moved = (3.0 * T).rowwise() + Eigen::RowVector3d(5, -2, 1);
  const Vertices expected = T.rowwise() - T.colwise().mean();
  EXPECT_LT((normalise_body(moved, spine) - expected).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(BodyNormalisation, BodyCropTrainingLearnsAndMeasuresTheNormalisedMeshes) {
  TempDir dir;
  const std::string data_dir = dir / "data";
  demea::testing::train_tiny_bundle(data_dir, dir / "ae.demea");
  render::RenderOptions render_options;
  render_options.sampling.size = 32;
  render::render_dataset(data_dir, dir / "images", render_options);
  ImageTrainOptions options;
  options.autoencoder = dir / "ae.demea";
  options.images = dir / "images";
  options.backbone = Backbone::ResNet18;
  options.width = 16;
  options.size = 32;
  options.epochs = 1;
  options.depth_normalisation = render::DepthNormalisation::BodyCrop;
  EXPECT_THROW(train_image_model(dir / "d2m.demea", options), Error);  // the dataset has no spine
  add_spine_regions(data_dir);
  const ImageTrainReport report = train_image_model(dir / "d2m.demea", options);
  // The stored test error is against the normalised meshes, image by image.
  const auto model = ImageModel::load(dir / "d2m.demea");
  EXPECT_EQ(model->depth_normalisation(), render::DepthNormalisation::BodyCrop);
  const Dataset data = Dataset::open(data_dir);
  const SpineLandmarks spine = spine_landmarks(data);
  std::vector<double> errors;
  for (const auto& entry : render::ImageSet::open(dir / "images").test) {
    const Vertices predicted = model->decode(model->encode_image(entry.path));
    const auto e = per_vertex_error(predicted, normalise_body(data.test().sample_vertices(entry.sample), spine));
    errors.insert(errors.end(), e.data(), e.data() + e.size());
  }
  EXPECT_NEAR(report.test_errors["mean"].get<double>(), summarize(errors).mean, 1e-4);
}

}  // namespace
