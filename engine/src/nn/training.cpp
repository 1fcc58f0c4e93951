// Network configuration, threads and the training loop (paper Sec. 3.4).
#include <ATen/Parallel.h>
#include <c10/util/Exception.h>
#include <torch/utils.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>
#include <thread>

#include "demea/atomic_file.hpp"
#include "demea/dataset.hpp"
#include "demea/error.hpp"
#include "demea/training.hpp"
#include "nn/bundle.hpp"
#include "nn/training_steps.hpp"

namespace demea {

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
    c.latent = j.at("latent").get<int>();
    c.encoder_widths = j.at("encoder_widths").get<std::vector<int>>();
    c.decoder_widths = j.at("decoder_widths").get<std::vector<int>>();
    c.chebyshev_order = j.at("chebyshev_order").get<int>();
    c.refine_chebyshev_order = j.at("refine_chebyshev_order").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(source, std::string("invalid architecture: ") + e.what());
  }
  try {
    c.validate();
  } catch (const Error& e) {
    throw Error(source, e.what());
  }
  return c;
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

// Fisher-Yates with our own integer draws, so the order is the same on every platform.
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
    out << "epoch,train_loss,val_error\n" << std::setprecision(9);
    for (const auto& row : curve)
      out << row["epoch"].get<int>() << ',' << row["train_loss"].get<double>() << ','
          << row["val_error"].get<double>() << '\n';
  });
}

}  // namespace

TrainReport train_model(const std::string& data_dir, const MeshTemplate& mesh_template,
                        const std::string& out, const TrainOptions& options, const Progress& progress) {
  options.network.validate();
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

  const std::string name = dataset_name(data);
  const int epochs = options.epochs > 0 ? options.epochs : (epoch_preset(name) > 0 ? epoch_preset(name) : 50);

  nn::BundleContent content;
  content.network = options.network;
  if (!content.network.uses_edl()) content.network.variant.clear();
  content.info.units = data.meta().units;
  content.info.hyper_parameters = {{"optimizer", "adam"},         {"learning_rate", options.learning_rate},
                                   {"beta1", options.beta1},      {"beta2", options.beta2},
                                   {"epsilon", options.epsilon},  {"batch_size", options.batch_size},
                                   {"epochs", epochs},            {"seed", options.seed},
                                   {"loss", content.network.variant == "gl" ? "graph_l1" : "per_vertex_l1"},
                                   {"max_samples", options.max_samples}};
  content.info.dataset = {{"dir", std::filesystem::absolute(data_dir).string()},
                          {"name", name},
                          {"provenance", data.meta().provenance},
                          {"train_samples", train_indices.size()},
                          {"validation_samples", val_indices.size()},
                          {"test_samples", data.test().samples()},
                          {"template", options.template_source}};
  content.info.training_curve = nlohmann::json::array();

  MeshTemplate t = mesh_template;
  nn::TrainingState state;
  int first_epoch = 1;
  if (options.resume && std::filesystem::exists(checkpoint_path(out))) {
    state = nn::load_checkpoint(checkpoint_path(out));
    if (state.bundle.content.network.to_json() != content.network.to_json())
      throw Error(checkpoint_path(out), "the checkpoint was trained with a different architecture");
    if (state.bundle.mesh_template.mesh.num_vertices() != t.mesh.num_vertices())
      throw Error(checkpoint_path(out), "the checkpoint's template does not match the dataset");
    t = state.bundle.mesh_template;
    content.normalisation = state.bundle.content.normalisation;
    content.info.training_curve = state.bundle.content.info.training_curve;
    first_epoch = state.epoch + 1;
  } else {
    torch::manual_seed(options.seed);
    content.normalisation = compute_normalisation(data.train(), train_indices);
    state.bundle.network = Autoencoder(t, content.network, content.normalisation.mean, content.normalisation.scale);
    state.adam = nn::AdamState(*state.bundle.network);
  }
  Autoencoder& network = state.bundle.network;
  const nn::AdamSettings adam{options.learning_rate, options.beta1, options.beta2, options.epsilon};

  TrainReport report;
  const auto total = static_cast<long long>(epochs) * static_cast<long long>(train_indices.size());
  long long done = static_cast<long long>(first_epoch - 1) * static_cast<long long>(train_indices.size());
  for (int epoch = first_epoch; epoch <= epochs; ++epoch) {
    network->train();
    const auto order = epoch_order(train_indices, options.seed, epoch);
    nn::LatentAccumulator latent_stats(content.network.latent);
    double loss_sum = 0;
    int64_t batches = 0;
    for (size_t start = 0; start < order.size(); start += static_cast<size_t>(options.batch_size)) {
      const size_t end = std::min(order.size(), start + static_cast<size_t>(options.batch_size));
      const std::vector<int64_t> batch(order.begin() + static_cast<long>(start), order.begin() + static_cast<long>(end));
      const double loss = nn::training_step(network, state.adam, adam, nn::gather_samples(data.train(), batch),
                                            &latent_stats);
      if (!std::isfinite(loss))
        throw Error(out, "training diverged (loss is not finite) in epoch " + std::to_string(epoch));
      loss_sum += loss;
      ++batches;
      done += static_cast<long long>(batch.size());
      std::ostringstream status;
      status << "epoch " << epoch << "/" << epochs << " loss " << std::setprecision(4) << loss;
      if (!progress.update(done, total, status.str())) throw Cancelled();
    }
    const double train_loss = loss_sum / static_cast<double>(std::max<int64_t>(1, batches));
    const double val_error = val_indices.empty() ? train_loss : nn::mean_vertex_error(network, data.train(), val_indices);
    content.info.training_curve.push_back({{"epoch", epoch}, {"train_loss", train_loss}, {"val_error", val_error}});
    content.latent = latent_stats.stats();
    state.epoch = epoch;
    state.bundle.content = content;
    state.bundle.mesh_template = t;
    // The checkpoint alone suffices to resume, so it goes first; the bundle follows.
    nn::save_checkpoint(checkpoint_path(out), state);
    make_bundle_file(content, t, network).save(out);
    write_loss_curve(loss_curve_path(out), content.info.training_curve);
    report.epochs_run += 1;
    report.final_train_loss = train_loss;
    report.final_val_error = val_error;
  }
  report.last_epoch = epochs;

  // The final bundle: latent statistics with the final weights over the whole training set, and
  // the errors on the test split.
  network->eval();
  content.latent = nn::latent_statistics(network, data.train(), train_indices);
  nlohmann::json test_errors = nn::test_errors(network, data, mesh_template.mesh.F);
  content.info.test_errors = test_errors;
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
