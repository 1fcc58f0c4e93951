#pragma once
// Pieces of training and evaluation shared by train_model, evaluate_model and the tests.
#include <ATen/ATen.h>

#include <string>
#include <vector>

#include "demea/data/dataset.hpp"
#include "nn/bundle.hpp"

namespace demea::nn {

class Communicator;
class GradientAverager;

struct AdamSettings {
  double learning_rate = 1e-4, beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;
};

// Adam (Kingma and Ba) with its moments held per parameter name, so a checkpoint can store them.
struct AdamState {
  AdamState() = default;
  explicit AdamState(torch::nn::Module& network);
  // One step of every parameter with a gradient: begin_step, then update for each.
  void step(torch::nn::Module& network, const AdamSettings& settings);
  void begin_step() { ++steps; }
  // Parameter i (in network.parameters() order) by its .grad(), with the corrections of the
  // current step; updates of different parameters may run on different threads.
  void update(size_t i, at::Tensor& parameter, const AdamSettings& settings);
  void to(const at::Device& device);  // the moments follow the network's parameters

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
  // Combines every rank's accumulator into the statistics of all their latents (no-op on 1 rank).
  void reduce_across(Communicator& communicator);

 private:
  int size_;
  int64_t count_ = 0;
  std::vector<double> sum_, squares_;
  std::vector<float> min_, max_;
};

// Where the network's parameters live; batches are moved there (every path below takes CPU
// tensors and returns CPU tensors, whatever the network's device).
at::Device device_of(Autoencoder& network);

// Samples `indices` of an array as a float tensor [B, N, 3] on the CPU.
at::Tensor gather_samples(const NpyArray& samples, const std::vector<int64_t>& indices);

// One optimisation step on a batch; returns the batch's loss. Adds the batch's latents to
// `latents`. With `averager` (several ranks) the gradients are scaled by `weight` and summed over
// the ranks (GradientAverager::begin) before Adam's step.
double training_step(Autoencoder& network, AdamState& adam, const AdamSettings& settings,
                     const at::Tensor& batch, LatentAccumulator* latents, GradientAverager* averager = nullptr,
                     double weight = 1.0);

// Reconstructions decode(encode(x)) without gradients, in batches.
at::Tensor reconstruct(Autoencoder& network, const at::Tensor& samples);

// Sum and count of the per-vertex Euclidean errors of the reconstructions of `indices`, and their mean.
struct ErrorSum {
  double sum = 0;
  int64_t count = 0;
};
ErrorSum vertex_error_sum(Autoencoder& network, const NpyArray& samples, const std::vector<int64_t>& indices);
double mean_vertex_error(Autoencoder& network, const NpyArray& samples, const std::vector<int64_t>& indices);
LatentStats latent_statistics(Autoencoder& network, const NpyArray& samples, const std::vector<int64_t>& indices);
// Error statistics on the test split (see evaluate_model).
nlohmann::json test_errors(Autoencoder& network, const Dataset& data, const Faces& faces,
                           const Progress& progress = {});

// The Adam moments as "adam.<parameter>.m" and ".v" tensors and metadata["checkpoint"] (epoch,
// steps), and back; read_adam_state throws demea::Error(file.source, ...) for a file without them.
void put_adam_state(const AdamState& adam, int epoch, TensorFile& file);
int read_adam_state(const TensorFile& file, AdamState& adam);  // returns the epoch

// The epoch's order of `indices`: a Fisher-Yates shuffle from our own integer draws, so it is the
// same on every platform and every rank.
std::vector<int64_t> epoch_order(std::vector<int64_t> indices, unsigned long long seed, int epoch);

// The curve [{"epoch","train_loss","val_error"}, ...] as CSV, written atomically.
void write_loss_curve(const std::string& path, const nlohmann::json& curve);

struct TrainingState {
  LoadedBundle bundle;
  AdamState adam;
  int epoch = 0;  // last completed epoch
};
// The checkpoint is a complete bundle plus "adam.*" tensors and metadata["checkpoint"].
void save_checkpoint(const std::string& path, const TrainingState& state);
TrainingState load_checkpoint(const std::string& path);

}  // namespace demea::nn
