// Training the image/depth-to-mesh networks (paper Sec. 3.5): the decoder of a trained
// autoencoder behind a new image encoder, both trained with the autoencoder's loss and settings.
#include <c10/util/Exception.h>
#include <torch/utils.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <optional>
#include <set>
#include <sstream>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/geometry/metrics.hpp"
#include "demea/reconstruct/body_normalisation.hpp"
#include "demea/reconstruct/image_to_mesh.hpp"
#include "demea/nn/training.hpp"
#include "nn/image_bundle.hpp"
#include "nn/training_steps.hpp"

namespace demea {

namespace {

constexpr int64_t kEvalBatch = 16;

struct Split {
  std::vector<render::ImageEntry> images;
  const NpyArray* meshes = nullptr;
  const SpineLandmarks* spine = nullptr;  // bodies (S.6): targets normalised to the template's spine
};

struct Settings {
  nn::AdamSettings adam;
  int epochs = 0, batch_size = 0;
};

// The autoencoder's hyper-parameters where the options leave them at 0.
Settings settings_from(const nlohmann::json& hyper, const ImageTrainOptions& options) {
  Settings s;
  s.adam.learning_rate = options.learning_rate > 0 ? options.learning_rate : hyper.value("learning_rate", 1e-4);
  s.adam.beta1 = hyper.value("beta1", 0.9);
  s.adam.beta2 = hyper.value("beta2", 0.999);
  s.adam.epsilon = hyper.value("epsilon", 1e-8);
  s.epochs = options.epochs > 0 ? options.epochs : hyper.value("epochs", 30);
  s.batch_size = options.batch_size > 0 ? options.batch_size : hyper.value("batch_size", 8);
  if (s.epochs < 1 || !(s.adam.learning_rate > 0)) throw Error("epochs and learning rate must be positive");
  if (s.batch_size < 2) throw Error("the batch size must be at least 2: the encoder's batch normalisation needs two images per step");
  return s;
}

at::Tensor load_batch(const std::vector<render::ImageEntry>& images, const nn::ImageBundle& b) {
  std::vector<std::vector<float>> inputs;
  for (const auto& entry : images)
    inputs.push_back(render::load_network_input(entry.path, b.modality, b.size, b.depth_normalisation));
  return nn::image_batch(inputs, b.encoder_config.channels, b.size);
}

std::vector<int64_t> samples_of(const std::vector<render::ImageEntry>& images) {
  std::vector<int64_t> samples;
  for (const auto& entry : images) samples.push_back(entry.sample);
  return samples;
}

// The meshes the images show, as the network learns and is measured on them: the dataset's, or
// S.6's centred bodies rescaled to the template's spine length.
at::Tensor target_meshes(const Split& split, const std::vector<render::ImageEntry>& images) {
  if (!split.spine) return nn::gather_samples(*split.meshes, samples_of(images));
  std::vector<at::Tensor> meshes;
  for (const auto& entry : images)
    meshes.push_back(nn::to_tensor(normalise_body(split.meshes->sample_vertices(entry.sample), *split.spine)));
  return at::stack(meshes);
}

// Per-vertex Euclidean errors of the reconstructions of every image of the split.
std::vector<double> split_errors(nn::ImageBundle& b, const Split& split, const Progress& progress) {
  at::NoGradGuard no_grad;
  b.network->eval();
  std::vector<double> errors;
  for (size_t start = 0; start < split.images.size(); start += kEvalBatch) {
    const std::vector<render::ImageEntry> batch(split.images.begin() + static_cast<long>(start),
                                                split.images.begin() + static_cast<long>(std::min(split.images.size(), start + kEvalBatch)));
    const auto predicted = b.network->forward(load_batch(batch, b).to(nn::device_of(b.network->autoencoder))).vertices.cpu();
    const auto truth = target_meshes(split, batch);
    for (int64_t i = 0; i < predicted.size(0); ++i) {
      const auto e = per_vertex_error(nn::to_vertices(predicted[i]), nn::to_vertices(truth[i]));
      errors.insert(errors.end(), e.data(), e.data() + e.size());
    }
    if (!progress.update(static_cast<long long>(start + batch.size()), static_cast<long long>(split.images.size()), "test images"))
      throw Cancelled();
  }
  b.network->train();
  return errors;
}

double one_step(nn::ImageBundle& b, nn::AdamState& adam, const nn::AdamSettings& settings, const at::Tensor& images,
                const at::Tensor& targets) {
  const auto device = nn::device_of(b.network->autoencoder);
  const auto target = targets.to(device);
  auto decoded = b.network->forward(images.to(device), true);
  auto loss = b.network->autoencoder->loss(decoded, target);
  b.network->zero_grad();
  loss.backward();
  adam.step(*b.network, settings);
  return loss.item<double>();
}

// Training and validation images: those of the dataset's validation samples validate.
void split_training_images(const render::ImageSet& images, const Dataset& data, long long max_samples, Split& train,
                           Split& validation) {
  const auto validation_indices = data.validation_indices();
  const std::set<int64_t> validating(validation_indices.begin(), validation_indices.end());
  for (const auto& entry : images.train) {
    if (entry.sample < 0 || entry.sample >= data.train().samples())
      throw Error(images.dir, "image " + entry.path + " shows training sample " + std::to_string(entry.sample) +
                                  ", which the dataset " + data.dir() + " does not have");
    (validating.count(entry.sample) ? validation : train).images.push_back(entry);
  }
  for (Split* split : {&train, &validation}) {
    split->meshes = &data.train();
    if (max_samples > 0 && static_cast<long long>(split->images.size()) > max_samples)
      split->images.resize(static_cast<size_t>(max_samples));
  }
  if (train.images.size() < 2)
    throw Error(images.dir, "needs at least 2 training images (batch normalisation), found " + std::to_string(train.images.size()));
}

void check_matches(const nn::ImageBundle& b, const ImageTrainOptions& options, const std::string& checkpoint) {
  if (b.encoder_config.backbone != options.backbone || b.encoder_config.width != options.width || b.modality != options.modality || b.size != options.size ||
      b.depth_normalisation != options.depth_normalisation)
    throw Error(checkpoint, "the checkpoint was trained with another backbone, width, modality, size or depth normalisation");
}

nn::ImageBundle start_from_autoencoder(const ImageTrainOptions& options) {
  nn::ImageBundle b;
  torch::manual_seed(options.seed);
  b.bundle = nn::load_bundle(options.autoencoder);
  b.bundle.content.info.image_encoder = nlohmann::json();
  b.encoder_config = {options.backbone, render::modality_channels(options.modality), b.bundle.content.network.latent,
                      options.width};
  b.modality = options.modality;
  b.size = options.size;
  b.depth_normalisation = options.depth_normalisation;
  auto encoder = nn::ImageEncoder(b.encoder_config);
  if (!options.encoder_weights.empty()) nn::load_encoder_weights(options.encoder_weights, *encoder);
  b.network = nn::ImageToMesh(encoder, b.bundle.network);
  b.network->train();
  return b;
}

nlohmann::json error_json(const std::vector<double>& errors, const std::string& units, size_t images) {
  const ErrorStats s = summarize(errors);
  return {{"mean", s.mean}, {"std", s.std}, {"median", s.median}, {"max", s.max},
          {"rms", s.rms},   {"units", units}, {"images", images}};
}

}  // namespace

ImageTrainReport train_image_model(const std::string& out, const ImageTrainOptions& options, const Progress& progress) {
  check_device(options.device);
  if (options.size < 32 || options.size > 4096) throw Error("--size must be between 32 and 4096 pixels");
  const render::ImageSet images = render::ImageSet::open(options.images);
  if (images.modality != options.modality)
    throw Error(options.images, std::string("holds ") + render::modality_name(images.modality) + " images, not " +
                                    render::modality_name(options.modality));
  const std::string data_dir =
      options.data_dir.empty() ? images.description["dataset"].value("dir", std::string()) : options.data_dir;
  const Dataset data = Dataset::open(data_dir);
  if (images.description["dataset"].value("train_samples", int64_t{-1}) != data.train().samples())
    throw Error(data_dir, "has " + std::to_string(data.train().samples()) + " training samples; the images in " +
                              options.images + " were rendered from another dataset");

  const std::string checkpoint = checkpoint_path(out);
  nn::ImageBundle b;
  nn::AdamState adam;
  int first_epoch = 1;
  if (options.resume && std::filesystem::exists(checkpoint)) {
    const TensorFile file = TensorFile::load(checkpoint);
    b = nn::read_image_bundle_file(file);
    check_matches(b, options, checkpoint);
    b.network->train();
    adam = nn::AdamState(*b.network);
    first_epoch = nn::read_adam_state(file, adam) + 1;
  } else {
    b = start_from_autoencoder(options);
    adam = nn::AdamState(*b.network);
  }
  b.network->to(torch::Device(options.device));
  adam.to(torch::Device(options.device));
  const int vertices = b.bundle.mesh_template.mesh.num_vertices();
  if (data.train().vertices() != vertices)
    throw Error(data_dir, "the dataset's meshes have " + std::to_string(data.train().vertices()) +
                              " vertices, the bundle's template " + std::to_string(vertices));
  Split train, validation, test{images.test, &data.test()};
  split_training_images(images, data, options.max_samples, train, validation);
  std::optional<SpineLandmarks> spine;
  if (options.depth_normalisation == render::DepthNormalisation::BodyCrop) spine = spine_landmarks(data);
  for (Split* split : {&train, &validation, &test}) split->spine = spine ? &*spine : nullptr;
  for (const auto& entry : test.images)
    if (entry.sample < 0 || entry.sample >= data.test().samples())
      throw Error(images.dir, "image " + entry.path + " shows test sample " + std::to_string(entry.sample) +
                                  ", which the dataset " + data.dir() + " does not have");
  const Settings settings = settings_from(b.bundle.content.info.hyper_parameters, options);

  nlohmann::json description = nn::image_encoder_json(b);
  if (!description.contains("training_curve")) description["training_curve"] = nlohmann::json::array();
  // The file name only: the bundle embeds the autoencoder, and a path would name the folder of the
  // machine that trained it (the shipped hand-demea-32-d2m named a training checkout).
  description["autoencoder"] = std::filesystem::path(options.autoencoder).filename().string();
  description["images"] = {{"dir", std::filesystem::absolute(options.images).string()},
                           {"train", train.images.size()}, {"validation", validation.images.size()}, {"test", test.images.size()},
                           {"noise", images.description.value("noise", "none")}};
  description["hyper_parameters"] = {{"optimizer", "adam"}, {"learning_rate", settings.adam.learning_rate},
                                     {"beta1", settings.adam.beta1}, {"beta2", settings.adam.beta2},
                                     {"epsilon", settings.adam.epsilon}, {"batch_size", settings.batch_size},
                                     {"epochs", settings.epochs}, {"seed", options.seed}, {"loss", "per_vertex_l1"}};

  ImageTrainReport report;
  for (const auto& p : b.network->parameters()) report.parameters += p.numel();
  const auto n = static_cast<long long>(train.images.size());
  long long done = static_cast<long long>(first_epoch - 1) * n;
  double step_seconds = 0;
  long long stepped = 0;
  std::vector<int64_t> positions(train.images.size());
  for (size_t i = 0; i < positions.size(); ++i) positions[i] = static_cast<int64_t>(i);
  for (int epoch = first_epoch; epoch <= settings.epochs; ++epoch) {
    const auto order = nn::epoch_order(positions, options.seed, epoch);
    double loss_sum = 0;
    int64_t batches = 0;
    const auto epoch_start = std::chrono::steady_clock::now();
    const auto step_size = static_cast<size_t>(settings.batch_size);
    for (size_t start = 0, end = 0; start < order.size(); start = end) {
      end = std::min(order.size(), start + step_size);
      // A last step of one image joins the step before: batch normalisation needs two.
      if (order.size() - end == 1) end = order.size();
      std::vector<render::ImageEntry> batch;
      for (size_t i = start; i < end; ++i) batch.push_back(train.images[static_cast<size_t>(order[i])]);
      const double loss = one_step(b, adam, settings.adam, load_batch(batch, b), target_meshes(train, batch));
      if (!std::isfinite(loss)) throw Error(out, "training diverged (loss is not finite) in epoch " + std::to_string(epoch));
      loss_sum += loss;
      ++batches;
      done += static_cast<long long>(batch.size());
      std::ostringstream status;
      status << "epoch " << epoch << "/" << settings.epochs << " loss " << std::setprecision(4) << loss;
      if (!progress.update(done, static_cast<long long>(settings.epochs) * n, status.str())) throw Cancelled();
    }
    step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_start).count();
    stepped += n;
    report.samples_per_second = static_cast<double>(stepped) / std::max(1e-9, step_seconds);
    const double train_loss = loss_sum / static_cast<double>(std::max<int64_t>(1, batches));
    double val_error = train_loss;
    if (!validation.images.empty()) {
      const auto errors = split_errors(b, validation, {});
      val_error = summarize(errors).mean;
    }
    description["training_curve"].push_back({{"epoch", epoch}, {"train_loss", train_loss}, {"val_error", val_error}});
    b.bundle.content.info.image_encoder = description;
    report.epochs_run += 1;
    report.final_train_loss = train_loss;
    report.final_val_error = val_error;
    // The checkpoint alone suffices to resume, so it goes first; the bundle follows.
    TensorFile file = nn::make_image_bundle_file(b);
    nn::put_adam_state(adam, epoch, file);
    file.save(checkpoint);
    nn::make_image_bundle_file(b).save(out);
    nn::write_loss_curve(loss_curve_path(out), description["training_curve"]);
  }
  report.last_epoch = settings.epochs;

  const auto errors = split_errors(b, test, progress);
  report.test_errors = error_json(errors, data.meta().units, test.images.size());
  description["test_errors"] = report.test_errors;
  b.bundle.content.info.image_encoder = description;
  nn::make_image_bundle_file(b).save(out);
  if (report.epochs_run == 0 && !description["training_curve"].empty()) {
    report.final_train_loss = description["training_curve"].back()["train_loss"].get<double>();
    report.final_val_error = description["training_curve"].back()["val_error"].get<double>();
  }
  return report;
}

}  // namespace demea
