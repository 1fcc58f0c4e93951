#include "nn/training_steps.hpp"

#include <c10/util/Exception.h>
#include <torch/autograd.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <random>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "demea/io/atomic_file.hpp"
#include "demea/core/error.hpp"
#include "demea/core/fit_floor.hpp"
#include "demea/geometry/metrics.hpp"
#include "demea/nn/model.hpp"
#include "demea/nn/training.hpp"
#include "nn/batch_shards.hpp"
#include "nn/distributed.hpp"

namespace demea::nn {

namespace {

struct AdamFactors {
  float beta1, keep1, beta2, keep2, root_correction2, epsilon, rate;
};

// Elements [from, n) of one parameter's update.
void adam_update_tail(float* p, float* m, float* v, const float* g, int64_t from, int64_t n, const AdamFactors& f) {
  for (int64_t j = from; j < n; ++j) {
    m[j] = f.beta1 * m[j] + f.keep1 * g[j];
    v[j] = f.beta2 * v[j] + f.keep2 * g[j] * g[j];
    p[j] -= f.rate * m[j] / (std::sqrt(v[j]) / f.root_correction2 + f.epsilon);
  }
}

#if defined(__x86_64__)
// Eight elements at a time; returns where the scalar tail starts (the scalar loop does not
// vectorise: std::sqrt may set errno). Measured side by side on the DEMEA network's 434,598
// parameters at one thread: 0.18 ms a step, LibTorch's element-wise operations 0.53 ms.
__attribute__((target("avx2"))) int64_t adam_update_avx2(float* p, float* m, float* v, const float* g, int64_t n,
                                                         const AdamFactors& f) {
  const __m256 beta1 = _mm256_set1_ps(f.beta1), keep1 = _mm256_set1_ps(f.keep1);
  const __m256 beta2 = _mm256_set1_ps(f.beta2), keep2 = _mm256_set1_ps(f.keep2);
  const __m256 root_c2 = _mm256_set1_ps(f.root_correction2), epsilon = _mm256_set1_ps(f.epsilon);
  const __m256 rate = _mm256_set1_ps(f.rate);
  int64_t j = 0;
  for (; j + 8 <= n; j += 8) {
    const __m256 gj = _mm256_loadu_ps(g + j);
    const __m256 mj = _mm256_add_ps(_mm256_mul_ps(beta1, _mm256_loadu_ps(m + j)), _mm256_mul_ps(keep1, gj));
    const __m256 vj =
        _mm256_add_ps(_mm256_mul_ps(beta2, _mm256_loadu_ps(v + j)), _mm256_mul_ps(_mm256_mul_ps(keep2, gj), gj));
    const __m256 denominator = _mm256_add_ps(_mm256_div_ps(_mm256_sqrt_ps(vj), root_c2), epsilon);
    _mm256_storeu_ps(m + j, mj);
    _mm256_storeu_ps(v + j, vj);
    _mm256_storeu_ps(p + j, _mm256_sub_ps(_mm256_loadu_ps(p + j), _mm256_div_ps(_mm256_mul_ps(rate, mj), denominator)));
  }
  return j;
}
#endif

void adam_update(float* p, float* m, float* v, const float* g, int64_t n, const AdamFactors& f) {
  int64_t done = 0;
#if defined(__x86_64__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) done = adam_update_avx2(p, m, v, g, n, f);
#endif
  adam_update_tail(p, m, v, g, done, n, f);
}

}  // namespace

AdamState::AdamState(torch::nn::Module& network) {
  for (const auto& item : network.named_parameters()) {
    names.push_back(item.key());
    first_moment.push_back(at::zeros_like(item.value()));
    second_moment.push_back(at::zeros_like(item.value()));
  }
}

void AdamState::step(torch::nn::Module& network, const AdamSettings& s) {
  begin_step();
  auto parameters = network.parameters();
  for (size_t i = 0; i < parameters.size(); ++i) update(i, parameters[i], s);
}

void AdamState::update(size_t i, at::Tensor& p, const AdamSettings& s) {
  if (!p.grad().defined()) return;
  at::NoGradGuard no_grad;
  const double correction1 = 1 - std::pow(s.beta1, static_cast<double>(steps));
  const double root_correction2 = std::sqrt(1 - std::pow(s.beta2, static_cast<double>(steps)));
  const double step_size = s.learning_rate / correction1;
  const auto& g = p.grad();
  auto &m = first_moment[i], &v = second_moment[i];
  const auto plain = [](const at::Tensor& t) { return t.is_cpu() && t.scalar_type() == at::kFloat && t.is_contiguous(); };
  if (!(plain(p) && plain(g) && plain(m) && plain(v))) {
    m.mul_(s.beta1).add_(g, 1 - s.beta1);
    v.mul_(s.beta2).addcmul_(g, g, 1 - s.beta2);
    auto denominator = (v.sqrt() / root_correction2).add_(s.epsilon);
    p.addcdiv_(m, denominator, -step_size);
    return;
  }
  // The same arithmetic in one pass over the four arrays instead of six passes of tensor ops.
  const AdamFactors f{static_cast<float>(s.beta1),       static_cast<float>(1 - s.beta1),
                      static_cast<float>(s.beta2),       static_cast<float>(1 - s.beta2),
                      static_cast<float>(root_correction2), static_cast<float>(s.epsilon),
                      static_cast<float>(step_size)};
  adam_update(p.data_ptr<float>(), m.data_ptr<float>(), v.data_ptr<float>(), g.data_ptr<float>(), p.numel(), f);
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

namespace {

// The step's samples split over the compute threads; one shard on a GPU, or with several ranks
// (GradientAverager sums the gradients while backward runs, and each rank has its cores already).
std::vector<BatchShard> step_shards(const at::Tensor& batch, GradientAverager* averager) {
  if (averager || !batch.is_cpu()) return {BatchShard{0, batch.size(0), at::get_num_threads()}};
  return split_batch(batch.size(0), at::get_num_threads());
}

}  // namespace

double training_step(Autoencoder& network, AdamState& adam, const AdamSettings& settings,
                     const at::Tensor& samples, LatentAccumulator* latents, GradientAverager* averager,
                     double weight) {
  const auto batch = samples.to(device_of(network));
  const auto shards = step_shards(batch, averager);
  if (shards.size() == 1) {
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
  // Each shard's loss is its mean weighted by its share of the batch, so the shards' gradients
  // sum to the gradient of the whole batch's mean loss.
  auto parameters = network->parameters();
  std::vector<std::vector<at::Tensor>> gradients(shards.size());
  std::vector<at::Tensor> codes(shards.size());
  std::vector<double> losses(shards.size());
  run_shards(shards, [&](size_t k) {
    const auto part = batch.narrow(0, shards[k].first, shards[k].size);
    auto z = network->encode(part);
    const double share = static_cast<double>(shards[k].size) / static_cast<double>(batch.size(0));
    auto loss = network->loss(network->decode(z, true), part) * share;
    gradients[k] = torch::autograd::grad({loss}, parameters, {}, false, false, /*allow_unused=*/true);
    codes[k] = z.detach();
    losses[k] = loss.item<double>();
  });
  // The sums and Adam's updates on the same threads, parameters shared out by size.
  std::vector<int64_t> sizes;
  for (const auto& p : parameters) sizes.push_back(p.numel());
  const auto groups = split_by_weight(sizes, shards.size());
  adam.begin_step();
  run_shards(shards, [&](size_t k) {
    at::NoGradGuard no_grad;
    for (size_t i : groups[k]) {
      at::Tensor sum;
      for (const auto& shard : gradients)
        if (shard[i].defined()) sum = sum.defined() ? sum.add_(shard[i]) : shard[i];
      parameters[i].mutable_grad() = sum;
      adam.update(i, parameters[i], settings);
    }
  });
  if (latents) latents->add(at::cat(codes));
  double loss = 0;
  for (double part : losses) loss += part;
  return loss;
}

at::Tensor reconstruct(Autoencoder& network, const at::Tensor& samples) {
  at::NoGradGuard no_grad;
  return map_shards(samples.to(device_of(network)),
                    [&](const at::Tensor& part) { return network->decode(network->encode(part)).vertices; })
      .cpu();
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
