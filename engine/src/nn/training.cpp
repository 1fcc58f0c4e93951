// Network configuration, threads and the training loop (paper Sec. 3.4).
#include <ATen/Parallel.h>
#include <c10/util/Exception.h>
#include <torch/cuda.h>
#include <torch/utils.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>
#include <thread>

#include "demea/io/atomic_file.hpp"
#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/core/fit_floor.hpp"
#include "demea/nn/training.hpp"
#include "nn/bundle.hpp"
#include "nn/distributed.hpp"
#include "nn/training_steps.hpp"

namespace demea {

std::string rotation_name(Rotation rotation) {
  switch (rotation) {
    case Rotation::Euler: return "euler";
    case Rotation::Quaternion: return "quaternion";
    case Rotation::SixD: return "6d";
  }
  return "euler";
}

Rotation parse_rotation(const std::string& name) {
  for (Rotation r : {Rotation::Euler, Rotation::Quaternion, Rotation::SixD})
    if (rotation_name(r) == name) return r;
  throw Error("unknown rotation '" + name + "' (expected euler, quaternion or 6d)");
}

int rotation_channels(Rotation rotation) {
  return rotation == Rotation::Euler ? 3 : rotation == Rotation::Quaternion ? 4 : 6;
}

void NetworkConfig::validate() const {
  const std::vector<std::string> models = {"demea", "ca", "mca", "fca", "fced"};
  if (std::find(models.begin(), models.end(), model) == models.end())
    throw Error("unknown model '" + model + "' (expected demea, ca, mca, fca or fced)");
  if (uses_edl()) {
    if (variant != "edl" && variant != "gl" && variant != "lp")
      throw Error("unknown variant '" + variant + "' (expected edl, gl or lp)");
  } else if (!variant.empty() && variant != "edl") {
    throw Error("variant '" + variant + "' needs an EDL model (demea or fced)");
  }
  if (rotation != Rotation::Euler && !(uses_edl() && variant == "edl"))
    throw Error("rotation '" + rotation_name(rotation) + "' needs the EDL variant edl (gl and lp decode no rotations)");
  if (conv != "spiral" && conv != "spectral")
    throw Error("unknown convolution '" + conv + "' (expected spiral or spectral)");
  if (latent < 1 || latent > 4096) throw Error("latent size must be between 1 and 4096");
  for (int w : encoder_widths)
    if (w < 1 || w > 4096) throw Error("encoder widths must be between 1 and 4096");
  for (int w : decoder_widths)
    if (w < 1 || w > 4096) throw Error("decoder widths must be between 1 and 4096");
  if (decoder_widths.empty()) throw Error("decoder widths must not be empty");
  if (chebyshev_order < 1 || chebyshev_order > 20 || refine_chebyshev_order < 1 || refine_chebyshev_order > 20)
    throw Error("Chebyshev orders must be between 1 and 20");
}

NetworkConfig NetworkConfig::fitted_to_levels(int levels) const {
  const int top = levels - 1;
  if (model == "fca" || model == "fced") return *this;  // no convolutions, no widths
  if (static_cast<int>(encoder_widths.size()) == top && static_cast<int>(decoder_widths.size()) == top + 1) return *this;
  const NetworkConfig paper;
  if (encoder_widths != paper.encoder_widths || decoder_widths != paper.decoder_widths || top < 4)
    throw Error("the template has " + std::to_string(levels) + " hierarchy levels: give " + std::to_string(top) +
                " encoder widths and " + std::to_string(top + 1) + " decoder widths");
  NetworkConfig fitted = *this;
  // Extra levels are the coarsest ones: the encoder ends, and the decoder starts, with them.
  for (int extra = 4; extra < top; ++extra) {
    fitted.encoder_widths.push_back(paper.encoder_widths.back());
    fitted.decoder_widths.insert(fitted.decoder_widths.begin(), paper.decoder_widths.front());
  }
  return fitted;
}

nlohmann::json NetworkConfig::to_json() const {
  return {{"model", model},
          {"variant", uses_edl() ? variant : std::string()},
          {"conv", conv},
          {"rotation", rotation_name(rotation)},
          {"latent", latent},
          {"encoder_widths", encoder_widths},
          {"decoder_widths", decoder_widths},
          {"chebyshev_order", chebyshev_order},
          {"refine_chebyshev_order", refine_chebyshev_order}};
}

NetworkConfig NetworkConfig::from_json(const nlohmann::json& j, const std::string& source) {
  NetworkConfig c;
  try {
    c.model = j.at("model").get<std::string>();
    c.variant = j.at("variant").get<std::string>();
    c.conv = j.at("conv").get<std::string>();
    c.rotation = parse_rotation(j.value("rotation", std::string("euler")));  // bundles before 0.2: Euler
    c.latent = j.at("latent").get<int>();
    c.encoder_widths = j.at("encoder_widths").get<std::vector<int>>();
    c.decoder_widths = j.at("decoder_widths").get<std::vector<int>>();
    c.chebyshev_order = j.at("chebyshev_order").get<int>();
    c.refine_chebyshev_order = j.at("refine_chebyshev_order").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(source, std::string("invalid architecture: ") + e.what());
  } catch (const Error& e) {
    throw Error(source, std::string("invalid architecture: ") + e.what());
  }
  try {
    c.validate();
  } catch (const Error& e) {
    throw Error(source, e.what());
  }
  return c;
}

const char* stop_reason_name(StopReason reason) {
  switch (reason) {
    case StopReason::Epochs: return "epochs";
    case StopReason::Budget: return "budget";
    case StopReason::Plateau: return "plateau";
  }
  return "?";
}

const char* schedule_name(LearningRateSchedule schedule) {
  return schedule == LearningRateSchedule::LinearOverBudget ? "linear-over-budget" : "constant";
}

LearningRateSchedule parse_schedule(const std::string& name) {
  for (auto schedule : {LearningRateSchedule::Constant, LearningRateSchedule::LinearOverBudget})
    if (name == schedule_name(schedule)) return schedule;
  throw Error("learning-rate schedule '" + name + "': expected constant or linear-over-budget");
}

int epoch_preset(const std::string& dataset_name) {
  std::string name = dataset_name;
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char ch) { return std::tolower(ch); });
  const std::vector<std::pair<std::string, int>> presets = {{"dfaust", 50}, {"hand", 30}, {"coma", 50}, {"cloth", 300}};
  for (const auto& [key, epochs] : presets)
    if (name.find(key) != std::string::npos) return epochs;
  return 0;
}

std::string checkpoint_path(const std::string& bundle_path) { return bundle_path + ".ckpt"; }

std::string loss_curve_path(const std::string& bundle_path) {
  std::filesystem::path p(bundle_path);
  return p.replace_extension(".loss.csv").string();
}

void set_compute_threads(int threads) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  at::set_num_threads(threads > 0 ? threads : cores);
}

int compute_threads() { return at::get_num_threads(); }

void DistributedOptions::validate() const {
  if (world_size < 1 || world_size > 65536) throw Error("world size must be between 1 and 65536");
  if (rank < 0 || rank >= world_size)
    throw Error("rank " + std::to_string(rank) + " is outside 0.." + std::to_string(world_size - 1) +
                " (world size " + std::to_string(world_size) + ")");
  if (master_port < 1 || master_port > 65535) throw Error("master port must be between 1 and 65535");
  if (master_addr.empty()) throw Error("the master address is empty");
  if (timeout_s < 1) throw Error("the distributed timeout must be at least 1 second");
}

DistributedOptions DistributedOptions::from_environment(const DistributedOptions& defaults) {
  DistributedOptions options = defaults;
  const auto integer = [](const char* variable, int& value) {
    const char* text = std::getenv(variable);
    if (!text || !*text) return;
    char* end = nullptr;
    const long parsed = std::strtol(text, &end, 10);
    if (*end != '\0' || parsed < 0 || parsed > 1 << 30)
      throw Error(std::string("environment variable ") + variable + "='" + text + "' is not a number");
    value = static_cast<int>(parsed);
  };
  integer("WORLD_SIZE", options.world_size);
  integer("RANK", options.rank);
  integer("MASTER_PORT", options.master_port);
  if (const char* addr = std::getenv("MASTER_ADDR"); addr && *addr) options.master_addr = addr;
  return options;
}

DistributedOptions DistributedOptions::from_environment() { return from_environment(DistributedOptions()); }

void check_device(const std::string& device) {
  if (device == "cpu") return;
  if (device.rfind("cuda", 0) != 0) throw Error("unknown device '" + device + "' (expected cpu or cuda[:N])");
  try {
    const torch::Device parsed(device);
    if (!torch::cuda::is_available())
      throw Error("device '" + device + "': this LibTorch build has no CUDA support or no GPU is visible "
                  "(Debian's libtorch is CPU-only; use --device cpu or a CUDA build of LibTorch)");
    if (parsed.has_index() && parsed.index() >= static_cast<int>(torch::cuda::device_count()))
      throw Error("device '" + device + "': only " + std::to_string(torch::cuda::device_count()) + " GPUs are visible");
  } catch (const c10::Error& e) {
    throw Error("unknown device '" + device + "': " + e.what_without_backtrace());
  }
}

namespace {

using nn::Autoencoder;

// The dataset's name for presets and provenance: meta.json's provenance "dataset"/"generator",
// else the folder name.
std::string dataset_name(const Dataset& data) {
  const auto& p = data.meta().provenance;
  for (const char* key : {"dataset", "generator", "name"})
    if (p.contains(key) && p[key].is_string()) return p[key].get<std::string>();
  return std::filesystem::path(data.dir()).filename().string();
}

nn::Normalisation compute_normalisation(const NpyArray& samples, const std::vector<int64_t>& indices) {
  const int64_t n = samples.vertices();
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(n * 3);
  for (int64_t i : indices) sum += Eigen::Map<const Eigen::VectorXf>(samples.sample(i), n * 3).cast<double>();
  const Eigen::VectorXd mean = sum / static_cast<double>(indices.size());
  double squares = 0;
  for (int64_t i : indices)
    squares += (Eigen::Map<const Eigen::VectorXf>(samples.sample(i), n * 3).cast<double>() - mean).squaredNorm();
  nn::Normalisation out;
  out.mean = Eigen::Map<const Vertices>(mean.data(), n, 3);
  out.scale = std::sqrt(squares / static_cast<double>(indices.size() * n * 3));
  if (!(out.scale > 1e-12)) out.scale = 1.0;  // every sample identical: nothing to scale
  return out;
}


}  // namespace

namespace {

// What every rank must agree on before the first step; rank 0's values are the reference.
void check_ranks_agree(nn::Communicator& communicator, const std::vector<int64_t>& facts,
                       const std::vector<std::string>& names) {
  if (communicator.world_size() == 1) return;
  auto reference = at::tensor(facts, at::kLong);
  std::vector<at::Tensor> one{reference};
  communicator.broadcast(one);
  std::string mismatch;
  for (size_t i = 0; i < facts.size(); ++i)
    if (reference[static_cast<int64_t>(i)].item<int64_t>() != facts[i])
      mismatch += (mismatch.empty() ? "" : ", ") + names[i] + " " + std::to_string(facts[i]) + " here, " +
                  std::to_string(reference[static_cast<int64_t>(i)].item<int64_t>()) + " on rank 0";
  auto disagree = at::full({1}, mismatch.empty() ? 0 : 1, at::kLong);
  communicator.max(disagree);
  if (!mismatch.empty())
    throw Error("distributed training, rank " + std::to_string(communicator.rank()) +
                ": this rank's data or options differ from rank 0's: " + mismatch);
  if (disagree.item<int64_t>() != 0)
    throw Error("distributed training, rank " + std::to_string(communicator.rank()) +
                ": another rank's data or options differ from rank 0's (its message says how)");
}

int64_t parameter_count(torch::nn::Module& module) {
  int64_t count = 0;
  for (const auto& p : module.parameters()) count += p.numel();
  return count;
}

// The fit floor of the model's graph on a few training meshes (demea/core/fit_floor.hpp), kept beside
// the test errors it bounds, so that Studio's bundle facts and `bundle inspect` show it.
nlohmann::json graph_fit_floor(const MeshTemplate& t, const Dataset& data, const std::vector<int64_t>& train_indices) {
  constexpr size_t kSamples = 16;
  std::vector<Vertices> targets;
  const size_t count = std::min(kSamples, train_indices.size());
  for (size_t i = 0; i < count; ++i) targets.push_back(data.train().sample_vertices(train_indices[i * train_indices.size() / count]));
  return to_json(fit_floor(t, targets));
}

}  // namespace

TrainReport train_model(const std::string& data_dir, const MeshTemplate& mesh_template,
                        const std::string& out, const TrainOptions& options, const Progress& progress) {
  options.network.validate();
  check_device(options.device);
  const Dataset data = Dataset::open(data_dir);
  if (data.train().vertices() != mesh_template.mesh.num_vertices())
    throw Error(data_dir, "the dataset has " + std::to_string(data.train().vertices()) +
                              " vertices per sample, the template " +
                              std::to_string(mesh_template.mesh.num_vertices()));
  std::vector<int64_t> train_indices = data.training_indices();
  if (options.max_samples > 0 && static_cast<int64_t>(train_indices.size()) > options.max_samples)
    train_indices.resize(static_cast<size_t>(options.max_samples));
  if (train_indices.empty()) throw Error(data_dir, "no training samples");
  std::vector<int64_t> val_indices = data.validation_indices();
  if (options.max_samples > 0 && static_cast<int64_t>(val_indices.size()) > options.max_samples)
    val_indices.resize(static_cast<size_t>(options.max_samples));
  if (options.batch_size < 1) throw Error("batch size must be at least 1");

  nn::Communicator communicator(options.distributed);
  const int world = communicator.world_size(), rank = communicator.rank();
  const bool root = communicator.is_root();
  const std::string name = dataset_name(data);
  const long long steps_per_epoch =
      (static_cast<long long>(train_indices.size()) + options.batch_size * world - 1) / (static_cast<long long>(options.batch_size) * world);
  if (options.steps < 0 || options.minutes < 0 || options.patience < 0)
    throw Error("--steps, --minutes and --patience must not be negative");
  if (!(options.learning_rate >= 0) || !std::isfinite(options.learning_rate))
    throw Error("--learning-rate must be a number of at least 0");
  const int epochs = options.steps > 0 ? static_cast<int>((options.steps + steps_per_epoch - 1) / std::max(1LL, steps_per_epoch))
                     : options.epochs > 0 ? options.epochs
                                          : (epoch_preset(name) > 0 ? epoch_preset(name) : 50);

  nn::BundleContent content;
  content.network = options.network;
  if (!content.network.uses_edl()) content.network.variant.clear();
  content.info.units = data.meta().units;
  content.info.hyper_parameters = {{"optimizer", "adam"},         {"learning_rate", options.learning_rate},
                                   {"beta1", options.beta1},      {"beta2", options.beta2},
                                   {"epsilon", options.epsilon},  {"batch_size", options.batch_size * world},
                                   {"learning_rate_schedule", schedule_name(options.schedule)},
                                   {"epochs", epochs},            {"seed", options.seed},
                                   {"steps", static_cast<long long>(epochs) * steps_per_epoch},
                                   {"minutes", options.minutes},  {"patience", options.patience},
                                   {"loss", content.network.variant == "gl" ? "graph_l1" : "per_vertex_l1"},
                                   {"max_samples", options.max_samples}, {"ranks", world}};
  content.info.dataset = {{"dir", std::filesystem::absolute(data_dir).string()},
                          {"name", name},
                          {"provenance", data.meta().provenance},
                          {"train_samples", train_indices.size()},
                          {"validation_samples", val_indices.size()},
                          {"test_samples", data.test().samples()},
                          {"template", options.template_source}};
  content.info.training_curve = nlohmann::json::array();

  // Only rank 0 reads the checkpoint: the others receive its weights and optimizer state.
  MeshTemplate t = mesh_template;
  nn::TrainingState state;
  int first_epoch = 1;
  if (root && options.resume && std::filesystem::exists(checkpoint_path(out))) {
    state = nn::load_checkpoint(checkpoint_path(out));
    if (state.bundle.content.network.to_json() != content.network.to_json())
      throw Error(checkpoint_path(out), "the checkpoint was trained with a different architecture");
    if (state.bundle.mesh_template.mesh.num_vertices() != t.mesh.num_vertices())
      throw Error(checkpoint_path(out), "the checkpoint's template does not match the dataset");
    t = state.bundle.mesh_template;
    content.normalisation = state.bundle.content.normalisation;
    content.info.training_curve = state.bundle.content.info.training_curve;
    first_epoch = state.epoch + 1;
    state.bundle.network->to(torch::Device(options.device));
    state.adam.to(torch::Device(options.device));
  } else {
    torch::manual_seed(options.seed);
    content.normalisation = compute_normalisation(data.train(), train_indices);
    state.bundle.network = Autoencoder(t, content.network, content.normalisation.mean, content.normalisation.scale);
    state.bundle.network->to(torch::Device(options.device));
    state.adam = nn::AdamState(*state.bundle.network);
  }
  Autoencoder& network = state.bundle.network;
  check_ranks_agree(communicator,
                    {t.mesh.num_vertices(), static_cast<int64_t>(train_indices.size()),
                     static_cast<int64_t>(val_indices.size()), content.network.latent, epochs, options.batch_size,
                     static_cast<int64_t>(options.seed), parameter_count(*network),
                     static_cast<int64_t>(std::hash<std::string>()(content.network.to_json().dump()) >> 1)},
                    {"template vertices", "training samples", "validation samples", "latent size", "epochs",
                     "batch size", "seed", "network parameters", "architecture hash"});
  if (world > 1) {
    auto progress_state = at::tensor(std::vector<int64_t>{first_epoch, state.adam.steps}, at::kLong);
    std::vector<at::Tensor> tensors{progress_state};
    nn::broadcast_module(communicator, *network);
    for (size_t i = 0; i < state.adam.first_moment.size(); ++i) {
      tensors.push_back(state.adam.first_moment[i]);
      tensors.push_back(state.adam.second_moment[i]);
    }
    communicator.broadcast(tensors);
    first_epoch = static_cast<int>(progress_state[0].item<int64_t>());
    state.adam.steps = progress_state[1].item<int64_t>();
  }
  nn::AdamSettings adam{options.learning_rate, options.beta1, options.beta2, options.epsilon};
  nn::GradientAverager averager(communicator, *network);

  // Every step takes world x batch_size samples of the epoch's order (the same order on every
  // rank, from the seed) and gives rank r its r-th part, so that 2 ranks x batch 4 see the
  // batches that 1 rank x batch 8 sees.
  const size_t step_size = static_cast<size_t>(options.batch_size) * static_cast<size_t>(world);
  std::vector<int64_t> my_val_indices;
  for (size_t i = static_cast<size_t>(rank); i < val_indices.size(); i += static_cast<size_t>(world))
    my_val_indices.push_back(val_indices[i]);

  TrainReport report;
  report.parameters = parameter_count(*network);
  double step_seconds = 0;
  long long stepped = 0;
  const auto total = static_cast<long long>(epochs) * static_cast<long long>(train_indices.size());
  long long done = static_cast<long long>(first_epoch - 1) * static_cast<long long>(train_indices.size());
  const auto budget_start = std::chrono::steady_clock::now();
  double last_epoch_seconds = 0, best_val = std::numeric_limits<double>::infinity();
  int since_best = 0;
  for (int epoch = first_epoch; epoch <= epochs; ++epoch) {
    // The share of the run still ahead: of its epochs, and of its time budget where it has one.
    double left = 1.0 - static_cast<double>(epoch - 1) / epochs;
    if (options.minutes > 0) {
      // Every rank takes the same decision (one rank over the budget stops all) and the same rate.
      const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - budget_start).count();
      const double budget = 60.0 * options.minutes;
      if (communicator.sum(epoch > first_epoch && spent + last_epoch_seconds > budget ? 1.0 : 0.0) > 0) {
        report.stop_reason = StopReason::Budget;
        break;
      }
      left = std::min(left, 1.0 - communicator.sum(spent) / world / budget);
    }
    if (options.schedule == LearningRateSchedule::LinearOverBudget)
      adam.learning_rate = options.learning_rate * std::max(0.02, left);
    // Under a falling rate a plateau counts once the rate is down to half: before, the high rate's
    // noisy validation error stopped mrfixit's 8-minute run after 100 s (0.62% of the diagonal).
    const bool plateau_counts = options.schedule == LearningRateSchedule::Constant || left < 0.5;
    if (options.patience > 0 && since_best >= options.patience && plateau_counts) {
      report.stop_reason = StopReason::Plateau;
      break;
    }
    network->train();
    const auto order = nn::epoch_order(train_indices, options.seed, epoch);
    nn::LatentAccumulator latent_stats(content.network.latent);
    double loss_sum = 0;
    int64_t batches = 0;
    const auto epoch_start = std::chrono::steady_clock::now();
    for (size_t start = 0; start < order.size(); start += step_size) {
      const size_t end = std::min(order.size(), start + step_size), in_step = end - start;
      const size_t first = start + in_step * static_cast<size_t>(rank) / static_cast<size_t>(world),
                   last = start + in_step * static_cast<size_t>(rank + 1) / static_cast<size_t>(world);
      // A rank left without samples in a short last step still joins the gradient sum, with zeros.
      const bool idle = first == last;
      const std::vector<int64_t> batch = idle ? std::vector<int64_t>{order[start]}
                                              : std::vector<int64_t>(order.begin() + static_cast<long>(first),
                                                                     order.begin() + static_cast<long>(last));
      const double weight = idle ? 0.0 : static_cast<double>(batch.size()) / static_cast<double>(in_step);
      const double loss = nn::training_step(network, state.adam, adam, nn::gather_samples(data.train(), batch),
                                            idle ? nullptr : &latent_stats, world > 1 ? &averager : nullptr, weight);
      if (!std::isfinite(loss))
        throw Error(out, "training diverged (loss is not finite) in epoch " + std::to_string(epoch));
      loss_sum += weight * loss;
      ++batches;
      done += static_cast<long long>(in_step);
      std::ostringstream status;
      status << "epoch " << epoch << "/" << epochs << " loss " << std::setprecision(4) << loss;
      if (world > 1) status << " (rank " << rank << "/" << world << ")";
      if (!progress.update(done, total, status.str())) throw Cancelled();
    }
    loss_sum = communicator.sum(loss_sum);
    last_epoch_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_start).count();
    step_seconds += last_epoch_seconds;
    stepped += static_cast<long long>(order.size());
    report.samples_per_second = static_cast<double>(stepped) / std::max(1e-9, step_seconds);
    latent_stats.reduce_across(communicator);
    const double train_loss = loss_sum / static_cast<double>(std::max<int64_t>(1, batches));
    double val_error = train_loss;
    if (!val_indices.empty()) {
      const auto [sum, count] = nn::vertex_error_sum(network, data.train(), my_val_indices);
      val_error = communicator.sum(sum) / std::max(1.0, communicator.sum(static_cast<double>(count)));
    }
    content.info.training_curve.push_back(
        {{"epoch", epoch}, {"train_loss", train_loss}, {"val_error", val_error}, {"learning_rate", adam.learning_rate}});
    since_best = val_error < best_val ? 0 : since_best + 1;
    best_val = std::min(best_val, val_error);
    content.latent = latent_stats.stats();
    state.epoch = epoch;
    report.epochs_run += 1;
    report.final_train_loss = train_loss;
    report.final_val_error = val_error;
    if (!root) continue;
    state.bundle.content = content;
    state.bundle.mesh_template = t;
    // The checkpoint alone suffices to resume, so it goes first; the bundle follows.
    nn::save_checkpoint(checkpoint_path(out), state);
    make_bundle_file(content, t, network).save(out);
    nn::write_loss_curve(loss_curve_path(out), content.info.training_curve);
  }
  report.last_epoch = state.epoch > 0 ? state.epoch : epochs;
  if (!root) return report;

  // The final bundle: latent statistics with the final weights over the whole training set, and
  // the errors on the test split.
  network->eval();
  content.latent = nn::latent_statistics(network, data.train(), train_indices);
  nlohmann::json test_errors = nn::test_errors(network, data, mesh_template.mesh.F);
  content.info.test_errors = test_errors;
  content.info.test_errors["artifacts"].erase("per_sample");  // demea eval --json has them; the bundle keeps the summary
  if (content.network.uses_edl()) test_errors["fit_floor"] = content.info.test_errors["fit_floor"] = graph_fit_floor(t, data, train_indices);
  make_bundle_file(content, t, network).save(out);
  report.test_errors = test_errors;
  if (report.epochs_run == 0 && !content.info.training_curve.empty()) {
    const auto& last = content.info.training_curve.back();
    report.final_train_loss = last["train_loss"].get<double>();
    report.final_val_error = last["val_error"].get<double>();
  }
  return report;
}

}  // namespace demea
