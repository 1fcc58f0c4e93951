#pragma once
// Pieces of training and evaluation shared by train_model, evaluate_model and the tests.
#include <ATen/ATen.h>

#include <string>
#include <vector>

#include "demea/dataset.hpp"
#include "nn/bundle.hpp"

namespace demea::nn {

struct AdamSettings {
  double learning_rate = 1e-4, beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;
};

// Adam (Kingma and Ba) with its moments held per parameter name, so a checkpoint can store them.
struct AdamState {
  AdamState() = default;
  explicit AdamState(torch::nn::Module& network);
  void step(torch::nn::Module& network, const AdamSettings& settings);

  int64_t steps = 0;
  std::vector<std::string> names;
  std::vector<at::Tensor> first_moment, second_moment;
};

// Running min/max/mean/std of latent codes.
class LatentAccumulator {
 public:
  explicit LatentAccumulator(int size);
  void add(const at::Tensor& latents);  // [B, size]
  LatentStats stats() const;

 private:
  int size_;
  int64_t count_ = 0;
  std::vector<double> sum_, squares_;
  std::vector<float> min_, max_;
};

// Samples `indices` of an array as a float tensor [B, N, 3].
at::Tensor gather_samples(const NpyArray& samples, const std::vector<int64_t>& indices);

// One optimisation step on a batch; returns the loss. Adds the batch's latents to `latents`.
double training_step(Autoencoder& network, AdamState& adam, const AdamSettings& settings,
                     const at::Tensor& batch, LatentAccumulator* latents);

// Reconstructions decode(encode(x)) without gradients, in batches.
at::Tensor reconstruct(Autoencoder& network, const at::Tensor& samples);

// Mean per-vertex Euclidean error of the reconstructions of `indices`.
double mean_vertex_error(Autoencoder& network, const NpyArray& samples, const std::vector<int64_t>& indices);
LatentStats latent_statistics(Autoencoder& network, const NpyArray& samples, const std::vector<int64_t>& indices);
// Error statistics on the test split (see evaluate_model).
nlohmann::json test_errors(Autoencoder& network, const Dataset& data, const Faces& faces,
                           const Progress& progress = {});

struct TrainingState {
  LoadedBundle bundle;
  AdamState adam;
  int epoch = 0;  // last completed epoch
};
// The checkpoint is a complete bundle plus "adam.*" tensors and metadata["checkpoint"].
void save_checkpoint(const std::string& path, const TrainingState& state);
TrainingState load_checkpoint(const std::string& path);

}  // namespace demea::nn
