// Reconstructing one image on one thread: the image encoder plus the decoder of the shipped hand
// DEMEA (latent 32, 1159 vertices), for ResNet-18 at 128 x 128 at widths 16 (the shipped demo) and
// 64, and ResNet-50 at 256 x 256 (the paper's), from prepared network input and from a 16-bit depth
// PNG on disk (decoding and resampling included); and one training step (batch 8, L1 loss, Adam) of
// the ResNet-18s, in images per second. The encoders' weights are freshly initialised: the time
// does not depend on their values.
#include <benchmark/benchmark.h>

#include <ATen/Parallel.h>
#include <torch/optim/adam.h>
#include <torch/utils.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include "demea/reconstruct/image_to_mesh.hpp"
#include "demea/render/image.hpp"
#include "nn/image_bundle.hpp"

namespace {

const std::string kHand = std::string(DEMEA_RESOURCE_DIR) + "/models/hand-demea-32.demea";

std::string scratch(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("demea_bench_image_" + std::to_string(::getpid()) + "_" + name)).string();
}

// An image-to-mesh bundle of the hand with a fresh encoder, written once per configuration.
demea::nn::ImageBundle hand_bundle(demea::Backbone backbone, int width, int size) {
  torch::manual_seed(1);
  demea::nn::ImageBundle b;
  b.bundle = demea::nn::load_bundle(kHand);
  b.encoder_config = {backbone, 1, b.bundle.content.network.latent, width};
  b.size = size;
  b.network = demea::nn::ImageToMesh(demea::nn::ImageEncoder(b.encoder_config), b.bundle.network);
  return b;
}

std::unique_ptr<demea::ImageModel> hand_model(demea::Backbone backbone, int width, int size) {
  demea::nn::ImageBundle b = hand_bundle(backbone, width, size);
  b.network->eval();
  const std::string path = scratch(std::string(demea::backbone_name(backbone)) + std::to_string(width) + ".demea");
  demea::nn::make_image_bundle_file(b).save(path);
  auto model = demea::ImageModel::load(path);
  std::filesystem::remove(path);
  return model;
}

// A 256 x 256 depth map: a slanted plane from 0.4 m to 0.6 m over the middle half of the view.
std::string depth_png() {
  demea::render::DepthImage depth{256, 256, std::vector<float>(256 * 256, 0.0f)};
  for (int row = 64; row < 192; ++row)
    for (int column = 64; column < 192; ++column)
      depth.metres[static_cast<size_t>(row * 256 + column)] = 0.4f + 0.2f * static_cast<float>(column - 64) / 128.0f;
  const std::string path = scratch("depth.png");
  demea::render::write_depth_png(path, depth);
  return path;
}

void BM_ReconstructPreparedInput(benchmark::State& state, demea::Backbone backbone, int width, int size) {
  at::set_num_threads(1);
  const auto model = hand_model(backbone, width, size);
  const std::vector<float> input(static_cast<size_t>(size * size), 0.0f);
  for (auto _ : state) {
    const auto latent = model->encode_inputs({input}).front();
    benchmark::DoNotOptimize(model->decode(latent));
  }
}

void BM_ReconstructDepthPng(benchmark::State& state, demea::Backbone backbone, int width, int size) {
  at::set_num_threads(1);
  const auto model = hand_model(backbone, width, size);
  const std::string png = depth_png();
  for (auto _ : state) benchmark::DoNotOptimize(model->decode(model->encode_image(png)));
  std::filesystem::remove(png);
}

// One optimisation step of encoder and decoder together, as demea train-image takes it.
void BM_TrainingStep(benchmark::State& state, demea::Backbone backbone, int width, int size) {
  at::set_num_threads(1);
  constexpr int kBatch = 8;
  demea::nn::ImageBundle b = hand_bundle(backbone, width, size);
  b.network->train();
  torch::optim::Adam adam(b.network->parameters(), torch::optim::AdamOptions(1e-4));
  const at::Tensor images = at::randn({kBatch, 1, size, size});
  const at::Tensor target = at::randn({kBatch, b.bundle.mesh_template.mesh.V.rows(), 3});
  for (auto _ : state) {
    adam.zero_grad();
    const at::Tensor loss = (b.network->forward(images, true).vertices - target).abs().mean();
    loss.backward();
    adam.step();
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}

BENCHMARK_CAPTURE(BM_ReconstructPreparedInput, resnet18_w16_128, demea::Backbone::ResNet18, 16, 128)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReconstructDepthPng, resnet18_w16_128, demea::Backbone::ResNet18, 16, 128)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReconstructPreparedInput, resnet18_128, demea::Backbone::ResNet18, 64, 128)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReconstructDepthPng, resnet18_128, demea::Backbone::ResNet18, 64, 128)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReconstructPreparedInput, resnet50_256, demea::Backbone::ResNet50, 64, 256)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReconstructDepthPng, resnet50_256, demea::Backbone::ResNet50, 64, 256)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrainingStep, resnet18_w16_128, demea::Backbone::ResNet18, 16, 128)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrainingStep, resnet18_128, demea::Backbone::ResNet18, 64, 128)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
