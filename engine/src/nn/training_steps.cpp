#include "nn/training_steps.hpp"

#include <c10/util/Exception.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <random>

#include "demea/io/atomic_file.hpp"
#include "demea/core/error.hpp"
#include "demea/core/fit_floor.hpp"
#include "demea/geometry/metrics.hpp"
#include "demea/nn/model.hpp"
#include "demea/nn/training.hpp"
#include "nn/distributed.hpp"

namespace demea::nn {

AdamState::AdamState(torch::nn::Module& network) {
  for (const auto& item : network.named_parameters()) {
    names.push_back(item.key());
    first_moment.push_back(at::zeros_like(item.value()));
    second_moment.push_back(at::zeros_like(item.value()));
  }
}

void AdamState::step(torch::nn::Module& network, const AdamSettings& s) {
  at::NoGradGuard no_grad;
  ++steps;
  const double correction1 = 1 - std::pow(s.beta1, static_cast<double>(steps));
  const double correction2 = 1 - std::pow(s.beta2, static_cast<double>(steps));
  auto parameters = network.parameters();
  for (size_t i = 0; i < parameters.size(); ++i) {
    auto& p = parameters[i];
    if (!p.grad().defined()) continue;
    const auto& g = p.grad();
    first_moment[i].mul_(s.beta1).add_(g, 1 - s.beta1);
    second_moment[i].mul_(s.beta2).addcmul_(g, g, 1 - s.beta2);
    auto denominator = (second_moment[i].sqrt() / std::sqrt(correction2)).add_(s.epsilon);
    p.addcdiv_(first_moment[i], denominator, -s.learning_rate / correction1);
  }
}

LatentAccumulator::LatentAccumulator(int size)
    : size_(size),
      sum_(static_cast<size_t>(size), 0.0),
      squares_(static_cast<size_t>(size), 0.0),
      min_(static_cast<size_t>(size), std::numeric_limits<float>::infinity()),
      max_(static_cast<size_t>(size), -std::numeric_limits<float>::infinity()) {}

void LatentAccumulator::add(const at::Tensor& latents) {
  auto z = latents.detach().cpu().to(at::kDouble).contiguous();
  const double* p = z.data_ptr<double>();
  for (int64_t b = 0; b < z.size(0); ++b, ++count_)
    for (int d = 0; d < size_; ++d) {
      const double v = p[b * size_ + d];
      sum_[static_cast<size_t>(d)] += v;
      squares_[static_cast<size_t>(d)] += v * v;
      min_[static_cast<size_t>(d)] = std::min(min_[static_cast<size_t>(d)], static_cast<float>(v));
      max_[static_cast<size_t>(d)] = std::max(max_[static_cast<size_t>(d)], static_cast<float>(v));
    }
}

LatentStats LatentAccumulator::stats() const {
  LatentStats s;
  const double n = static_cast<double>(std::max<int64_t>(1, count_));
  for (int d = 0; d < size_; ++d) {
    const double mean = sum_[static_cast<size_t>(d)] / n;
    s.mean.push_back(static_cast<float>(mean));
    s.std.push_back(static_cast<float>(std::sqrt(std::max(0.0, squares_[static_cast<size_t>(d)] / n - mean * mean))));
    s.min.push_back(count_ ? min_[static_cast<size_t>(d)] : 0.0f);
    s.max.push_back(count_ ? max_[static_cast<size_t>(d)] : 0.0f);
  }
  return s;
}

void LatentAccumulator::reduce_across(Communicator& communicator) {
  if (communicator.world_size() == 1) return;
  auto sums = at::tensor(sum_, at::kDouble), squares = at::tensor(squares_, at::kDouble);
  auto count = at::full({1}, count_, at::kLong);
  auto low = at::tensor(min_, at::kFloat), high = at::tensor(max_, at::kFloat);
  communicator.sum(sums);
  communicator.sum(squares);
  communicator.sum(count);
  communicator.min(low);
  communicator.max(high);
  count_ = count.item<int64_t>();
  for (int d = 0; d < size_; ++d) {
    const auto i = static_cast<size_t>(d);
    sum_[i] = sums[d].item<double>(), squares_[i] = squares[d].item<double>();
    min_[i] = low[d].item<float>(), max_[i] = high[d].item<float>();
  }
}

at::Tensor gather_samples(const NpyArray& samples, const std::vector<int64_t>& indices) {
  const int64_t n = samples.vertices();
  auto batch = at::empty({static_cast<int64_t>(indices.size()), n, 3}, at::kFloat);
  float* out = batch.data_ptr<float>();
  for (size_t b = 0; b < indices.size(); ++b)
    std::copy(samples.sample(indices[b]), samples.sample(indices[b]) + n * 3, out + static_cast<int64_t>(b) * n * 3);
  return batch;
}

at::Device device_of(Autoencoder& network) { return network->parameters().front().device(); }

void AdamState::to(const at::Device& device) {
  for (auto& m : first_moment) m = m.to(device);
  for (auto& v : second_moment) v = v.to(device);
}

double training_step(Autoencoder& network, AdamState& adam, const AdamSettings& settings,
                     const at::Tensor& samples, LatentAccumulator* latents, GradientAverager* averager,
                     double weight) {
  const auto batch = samples.to(device_of(network));
  auto z = network->encode(batch);
  auto decoded = network->decode(z, true);
  auto loss = network->loss(decoded, batch);
  network->zero_grad();
  if (averager) averager->begin(weight);
  loss.backward();
  if (averager) averager->finish();
  adam.step(*network, settings);
  if (latents) latents->add(z);
  return loss.item<double>();
}

at::Tensor reconstruct(Autoencoder& network, const at::Tensor& samples) {
  at::NoGradGuard no_grad;
  return network->decode(network->encode(samples.to(device_of(network)))).vertices.cpu();
}

namespace {

constexpr int64_t kEvalBatch = 16;

template <typename Visit>
void for_each_batch(const NpyArray& samples, const std::vector<int64_t>& indices, Visit visit) {
  for (size_t start = 0; start < indices.size(); start += kEvalBatch) {
    const size_t end = std::min(indices.size(), start + static_cast<size_t>(kEvalBatch));
    const std::vector<int64_t> batch(indices.begin() + static_cast<long>(start), indices.begin() + static_cast<long>(end));
    visit(batch, gather_samples(samples, batch));
  }
}

}  // namespace

ErrorSum vertex_error_sum(Autoencoder& network, const NpyArray& samples, const std::vector<int64_t>& indices) {
  network->eval();
  double sum = 0;
  int64_t count = 0;
  for_each_batch(samples, indices, [&](const std::vector<int64_t>&, const at::Tensor& x) {
    auto recon = reconstruct(network, x);
    for (int64_t b = 0; b < x.size(0); ++b) {
      const auto errors = per_vertex_error(to_vertices(recon[b]), to_vertices(x[b]));
      sum += errors.sum();
      count += errors.size();
    }
  });
  network->train();
  return {sum, count};
}

double mean_vertex_error(Autoencoder& network, const NpyArray& samples, const std::vector<int64_t>& indices) {
  const ErrorSum e = vertex_error_sum(network, samples, indices);
  return e.count ? e.sum / static_cast<double>(e.count) : 0.0;
}

LatentStats latent_statistics(Autoencoder& network, const NpyArray& samples, const std::vector<int64_t>& indices) {
  at::NoGradGuard no_grad;
  LatentAccumulator accumulator(network->config().latent);
  for_each_batch(samples, indices, [&](const std::vector<int64_t>&, const at::Tensor& x) {
    accumulator.add(network->encode(x.to(device_of(network))));
  });
  return accumulator.stats();
}

namespace {

nlohmann::json artifacts_json(const ArtifactStats& a) {
  return {{"edge_change_p99", a.edge_change_p99},
          {"edge_change_max", a.edge_change_max},
          {"normal_deviation_p95_deg", a.normal_deviation_p95_deg}};
}

// The figures of one named vertex set of the template (meta.json "regions").
struct RegionMeasure {
  std::string name;
  const std::vector<int>* vertices;
  ArtifactPool artifacts;
  double error_sum = 0;
  int64_t error_count = 0;

  void add(const Vertices& predicted, const Vertices& reference, const Eigen::VectorXd& vertex_errors) {
    artifacts.add(predicted, reference);
    for (int v : *vertices) error_sum += vertex_errors[v];
    error_count += static_cast<int64_t>(vertices->size());
  }
  nlohmann::json summary() const {
    nlohmann::json j = artifacts_json(artifacts.pooled());
    j["vertices"] = vertices->size();
    j["faces"] = artifacts.faces();
    j["mean"] = error_count ? error_sum / static_cast<double>(error_count) : 0.0;
    return j;
  }
};

}  // namespace

nlohmann::json test_errors(Autoencoder& network, const Dataset& data, const Faces& faces, const Progress& progress) {
  network->eval();
  std::vector<int64_t> indices(static_cast<size_t>(data.test().samples()));
  for (size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<int64_t>(i);
  std::vector<double> errors;
  errors.reserve(indices.size() * static_cast<size_t>(data.test().vertices()));
  ArtifactPool whole(faces);
  std::vector<RegionMeasure> regions;
  for (const auto& [name, vertices] : data.meta().regions)
    regions.push_back({name, &vertices, ArtifactPool(faces_within(faces, vertices))});
  nlohmann::json per_sample = {{"edge_change_p99", nlohmann::json::array()},
                               {"edge_change_max", nlohmann::json::array()},
                               {"normal_deviation_p95_deg", nlohmann::json::array()}};
  long long done = 0;
  for_each_batch(data.test(), indices, [&](const std::vector<int64_t>& batch, const at::Tensor& x) {
    auto recon = reconstruct(network, x);
    for (int64_t b = 0; b < x.size(0); ++b) {
      const Vertices predicted = to_vertices(recon[b]), reference = to_vertices(x[b]);
      const auto e = per_vertex_error(predicted, reference);
      errors.insert(errors.end(), e.data(), e.data() + e.size());
      const ArtifactStats a = whole.add(predicted, reference);
      per_sample["edge_change_p99"].push_back(a.edge_change_p99);
      per_sample["edge_change_max"].push_back(a.edge_change_max);
      per_sample["normal_deviation_p95_deg"].push_back(a.normal_deviation_p95_deg);
      for (auto& region : regions) region.add(predicted, reference, e);
    }
    done += static_cast<long long>(batch.size());
    if (!progress.update(done, static_cast<long long>(indices.size()))) throw Cancelled();
  });
  const ErrorStats s = summarize(errors);
  nlohmann::json artifacts = artifacts_json(whole.pooled());
  artifacts["per_sample"] = per_sample;
  nlohmann::json result = {{"mean", s.mean},
                           {"std", s.std},
                           {"median", s.median},
                           {"max", s.max},
                           {"rms", s.rms},
                           {"units", data.meta().units},
                           {"samples", indices.size()},
                           {"edge_distortion_mean", whole.mean_edge_distortion()},
                           {"artifacts", artifacts}};
  for (const auto& region : regions) result["regions"][region.name] = region.summary();
  return result;
}

void put_adam_state(const AdamState& adam, int epoch, TensorFile& file) {
  for (size_t i = 0; i < adam.names.size(); ++i) {
    for (const auto& [suffix, tensor] : {std::pair{".m", &adam.first_moment[i]}, std::pair{".v", &adam.second_moment[i]}}) {
      auto t = tensor->detach().cpu().to(at::kFloat).contiguous();
      file.put_floats("adam." + adam.names[i] + suffix, std::vector<float>(t.data_ptr<float>(), t.data_ptr<float>() + t.numel()),
                      t.sizes().vec());
    }
  }
  file.metadata["checkpoint"] = {{"epoch", epoch}, {"adam_steps", adam.steps}};
}

int read_adam_state(const TensorFile& file, AdamState& adam) {
  const std::string& path = file.source;
  const auto& meta = file.metadata;
  if (!meta.contains("checkpoint")) throw Error(path, "not a training checkpoint");
  int epoch = 0;
  try {
    epoch = meta["checkpoint"].at("epoch").get<int>();
    adam.steps = meta["checkpoint"].at("adam_steps").get<int64_t>();
  } catch (const nlohmann::json::exception&) {
    throw Error(path, "invalid checkpoint metadata");
  }
  at::NoGradGuard no_grad;
  for (size_t i = 0; i < adam.names.size(); ++i) {
    for (const auto& [suffix, tensor] : {std::pair{".m", &adam.first_moment[i]}, std::pair{".v", &adam.second_moment[i]}}) {
      const std::string name = "adam." + adam.names[i] + suffix;
      auto values = file.get_floats(name);
      if (static_cast<int64_t>(values.size()) != tensor->numel()) throw Error(path, "tensor " + name + " has the wrong size");
      tensor->copy_(at::from_blob(values.data(), tensor->sizes(), at::kFloat));
    }
  }
  return epoch;
}

std::vector<int64_t> epoch_order(std::vector<int64_t> indices, unsigned long long seed, int epoch) {
  std::mt19937_64 rng(seed * 1000003ULL + static_cast<unsigned long long>(epoch));
  for (size_t i = indices.size(); i > 1; --i) {
    const size_t j = static_cast<size_t>(rng() % i);
    std::swap(indices[i - 1], indices[j]);
  }
  return indices;
}

void write_loss_curve(const std::string& path, const nlohmann::json& curve) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "epoch,train_loss,val_error,learning_rate\n" << std::setprecision(9);
    for (const auto& row : curve) {
      out << row["epoch"].get<int>() << ',' << row["train_loss"].get<double>() << ',' << row["val_error"].get<double>() << ',';
      if (row.contains("learning_rate")) out << row["learning_rate"].get<double>();  // empty for older checkpoints
      out << '\n';
    }
  });
}

void save_checkpoint(const std::string& path, const TrainingState& state) {
  TensorFile file = make_bundle_file(state.bundle.content, state.bundle.mesh_template, state.bundle.network);
  put_adam_state(state.adam, state.epoch, file);
  file.save(path);
}

TrainingState load_checkpoint(const std::string& path) {
  const TensorFile file = TensorFile::load(path);
  TrainingState state;
  state.bundle = read_bundle_file(file);
  state.adam = AdamState(*state.bundle.network);
  state.epoch = read_adam_state(file, state.adam);
  state.bundle.network->train();
  return state;
}

}  // namespace demea::nn

namespace demea {

nlohmann::json evaluate_model(const std::string& bundle_path, const std::string& data_dir, const Progress& progress) {
  auto bundle = nn::load_bundle(bundle_path);
  const Dataset data = Dataset::open(data_dir);
  if (data.test().vertices() != bundle.mesh_template.mesh.num_vertices())
    throw Error(data_dir, "the dataset's meshes have " + std::to_string(data.test().vertices()) +
                              " vertices, the model's template " +
                              std::to_string(bundle.mesh_template.mesh.num_vertices()));
  return nn::test_errors(bundle.network, data, bundle.mesh_template.mesh.F, progress);
}

nlohmann::json evaluate_bundle(const std::string& bundle_path, const std::string& data_dir, int fit_samples,
                               const Progress& progress) {
  nlohmann::json result = evaluate_model(bundle_path, data_dir, progress);
  if (fit_samples <= 0) return result;
  const auto model = Model::load(bundle_path);
  if (!model->has_ed_graph()) return result;
  FitFloorOptions options;
  options.samples = fit_samples;
  result["fit_floor"] = to_json(fit_floor_on_dataset(model->mesh_template(), data_dir, options));
  return result;
}

}  // namespace demea
