// Autoencoders, training, bundles and demea::Model on a small icosphere template.
#include <gtest/gtest.h>

#include <ATen/ATen.h>
#include <torch/utils.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <omp.h>
#include <thread>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/geometry/metrics.hpp"
#include "demea/nn/model.hpp"
#include "demea/nn/training.hpp"
#include "core/openmp_threads.hpp"
#include "nn/bundle.hpp"
#include "nn/training_steps.hpp"
#include "small_training.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;
using namespace demea::testing;
namespace fs = std::filesystem;

at::Tensor batch_of(const std::vector<int>& ks) {
  std::vector<at::Tensor> rows;
  for (int k : ks) rows.push_back(nn::to_tensor(shape(k)));
  return at::stack(rows);
}

nn::Autoencoder make_network(const NetworkConfig& c) {
  torch::manual_seed(11);
  return nn::Autoencoder(small_template(), c, small_template().mesh.V, 0.5);
}

// Model::decode's scope: one OpenMP thread for the calling thread while it lasts, the caller's
// count afterwards, and other threads' counts untouched meanwhile.
TEST(OpenMpThreads, HoldsForTheCallingThreadAndItsScopeOnly) {
  const auto fresh_thread_count = [] {
    int count = 0;
    std::thread([&count] { count = omp_get_max_threads(); }).join();
    return count;
  };
  const int before = fresh_thread_count();
  omp_set_num_threads(3);
  {
    demea::OpenMpThreads one(1);
    EXPECT_EQ(omp_get_max_threads(), 1);
    EXPECT_EQ(fresh_thread_count(), before);
  }
  EXPECT_EQ(omp_get_max_threads(), 3);
}

TEST(NetworkConfig, WidthsFitTheLevelsOfTheTemplate) {
  const NetworkConfig paper;
  EXPECT_EQ(paper.fitted_to_levels(5).encoder_widths, paper.encoder_widths);
  const NetworkConfig six = paper.fitted_to_levels(6);
  EXPECT_EQ(six.encoder_widths, (std::vector<int>{16, 32, 64, 128, 128}));
  EXPECT_EQ(six.decoder_widths, (std::vector<int>{128, 128, 64, 32, 32, 16}));
  EXPECT_THROW(small_config("demea").fitted_to_levels(6), Error);  // widths of its own: no guess
  EXPECT_THROW(paper.fitted_to_levels(4), Error);
  NetworkConfig fc = paper;
  fc.model = "fca";
  fc.variant = "";
  EXPECT_NO_THROW(fc.fitted_to_levels(7));
}

TEST(Template, AMeshOver80kVerticesGetsADeeperGraphAndMoreLevelsThatTheNetworkUses) {
  // 90k vertices: level 2 would hold 5625 nodes, more than four times the 1256 cap, so the graph
  // moves to level 3 (1256 nodes) and a sixth level keeps two levels below it.
  const MeshTemplate t = build_template(demea::testing::body_like(90000));
  const std::vector<int> sizes = t.level_sizes();
  ASSERT_EQ(sizes.size(), 6u);
  EXPECT_EQ(t.graph_level, 3);
  EXPECT_EQ(t.graph.num_nodes(), 1256);
  for (size_t k = 1; k < sizes.size(); ++k) EXPECT_LT(sizes[k], sizes[k - 1]);
  EXPECT_EQ(t.skinning.nodes.cols(), 12);
  NetworkConfig c;
  c.latent = 8;
  torch::manual_seed(1);
  nn::Autoencoder network(t, c, t.mesh.V, 1.0);
  EXPECT_EQ(network->config().decoder_widths.size(), 6u);
  at::NoGradGuard no_grad;
  const auto decoded = network->decode(at::zeros({1, 8}));
  EXPECT_EQ(decoded.vertices.size(1), t.mesh.num_vertices());
  EXPECT_EQ(decoded.nodes.size(1), 1256);
  // The DFaust-sized template keeps the paper's five levels with its graph on level 2.
  const MeshTemplate dfaust = build_template(demea::testing::body_like(6890));
  EXPECT_EQ(dfaust.level_sizes().size(), 5u);
  EXPECT_EQ(dfaust.graph_level, 2);
}

TEST(Autoencoder, EveryModelDecodesMeshesOfTheTemplateSize) {
  const auto n = small_template().mesh.num_vertices();
  for (const auto& c : {small_config("demea"), small_config("demea", "gl"), small_config("demea", "lp"),
                        small_config("demea", "edl", "spectral"), small_config("ca"), small_config("mca"),
                        small_config("fca"), small_config("fced"), small_config("ca", "", "spectral")}) {
    auto net = make_network(c);
    auto z = net->encode(batch_of({0, 1, 2}));
    ASSERT_EQ(z.sizes(), (std::vector<int64_t>{3, 4})) << c.model;
    auto decoded = net->decode(z);
    ASSERT_EQ(decoded.vertices.sizes(), (std::vector<int64_t>{3, n, 3})) << c.model << "/" << c.variant;
    if (c.uses_edl()) {
      EXPECT_EQ(decoded.nodes.size(1), small_template().graph.num_nodes());
    }
  }
}

// Folding the hierarchy's resampling into the spiral convolutions changes the cost, not the
// function: outputs and weight gradients match the literal layer order.
TEST(Autoencoder, FoldedResamplingIsTheSameFunction) {
  for (const auto& c : {small_config("demea"), small_config("ca"), small_config("mca"),
                        small_config("demea", "edl", "spectral")}) {
    torch::manual_seed(11);
    nn::Autoencoder folded(small_template(), c, small_template().mesh.V, 0.5, true);
    nn::Autoencoder literal(small_template(), c, small_template().mesh.V, 0.5, false);
    const auto from = folded->named_parameters(), to = literal->named_parameters();
    ASSERT_EQ(from.size(), to.size()) << c.model;
    {
      at::NoGradGuard guard;
      for (const auto& item : from) to[item.key()].copy_(item.value());
    }
    const auto x = batch_of({0, 1, 2});
    auto loss_of = [&](nn::Autoencoder& net) {
      auto decoded = net->decode(net->encode(x), true);
      return net->loss(decoded, x);
    };
    auto folded_loss = loss_of(folded), literal_loss = loss_of(literal);
    EXPECT_NEAR(folded_loss.item<double>(), literal_loss.item<double>(), 1e-6) << c.model << "/" << c.conv;
    folded_loss.backward();
    literal_loss.backward();
    for (const auto& item : from) {
      const auto& expected = to[item.key()].grad();
      EXPECT_TRUE(at::allclose(item.value().grad(), expected, 1e-4, 1e-6)) << c.model << " " << item.key();
    }
  }
}

TEST(Autoencoder, TinyDemeaOverfitsFourSamples) {
  auto net = make_network(small_config("demea"));
  nn::AdamState adam(*net);
  const nn::AdamSettings settings{1e-3, 0.9, 0.999, 1e-8};
  auto x = batch_of({0, 1, 2, 3});
  double first = 0, last = 0;
  for (int step = 0; step < 100; ++step) {
    last = nn::training_step(net, adam, settings, x, nullptr);
    if (step == 0) first = last;
  }
  EXPECT_LT(last, 0.25 * first) << "first " << first << " last " << last;
}

TEST(Autoencoder, EveryRotationFormTrainsAndRoundTripsThroughABundle) {
  for (auto rotation : {Rotation::Quaternion, Rotation::SixD}) {
    NetworkConfig c = small_config("demea");
    c.rotation = rotation;
    auto net = make_network(c);
    nn::AdamState adam(*net);
    auto x = batch_of({0, 1, 2, 3});
    double first = 0, last = 0;
    for (int step = 0; step < 100; ++step) {
      last = nn::training_step(net, adam, nn::AdamSettings{1e-3, 0.9, 0.999, 1e-8}, x, nullptr);
      if (step == 0) first = last;
    }
    // Euler reaches a quarter of its first loss in these 100 steps (TinyDemeaOverfitsFourSamples);
    // the quaternion form was measured slower here (0.308 -> 0.126), so the bar is a half.
    EXPECT_LT(last, 0.5 * first) << rotation_name(rotation) << ": first " << first << " last " << last;
    EXPECT_EQ(NetworkConfig::from_json(c.to_json(), "test").rotation, rotation);
  }
  NetworkConfig gl = small_config("demea", "gl");
  gl.rotation = Rotation::SixD;
  EXPECT_THROW(gl.validate(), Error);
  nlohmann::json old = small_config("demea").to_json();
  old.erase("rotation");  // bundles written before the choice existed
  EXPECT_EQ(NetworkConfig::from_json(old, "old").rotation, Rotation::Euler);
}

TEST(Autoencoder, GraphLossVariantTrainsOnNodes) {
  auto net = make_network(small_config("demea", "gl"));
  auto x = batch_of({0, 1});
  auto decoded = net->decode(net->encode(x), true);
  EXPECT_FALSE(decoded.vertices.defined());  // GL trains without the EDL
  auto loss = net->loss(decoded, x);
  auto manual = (decoded.nodes - x.index_select(1, at::tensor(std::vector<int64_t>(
                                                            small_template().graph.node_vertex.data(),
                                                            small_template().graph.node_vertex.data() +
                                                                small_template().graph.num_nodes()))))
                    .abs().sum(-1).mean();
  EXPECT_NEAR(loss.item<double>(), manual.item<double>(), 1e-6);
}

// --- bundles ---------------------------------------------------------------------------------

std::string write_bundle(const TempDir& dir, const NetworkConfig& c, const BundleInfo& info = {}) {
  auto net = make_network(c);
  nn::BundleContent content;
  content.info = info;
  content.network = c;
  content.info.units = "m";
  content.normalisation = {small_template().mesh.V, 0.5};
  content.latent = {{0, 0, 0, 0}, {1, 1, 1, 1}, {-1, -1, -1, -1}, {1, 1, 1, 1}};
  const std::string path = dir / "model.demea";
  nn::make_bundle_file(content, small_template(), net).save(path);
  return path;
}

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<long>(bytes.size()));
}

TEST(Bundle, RoundTripDecodesIdentically) {
  TempDir dir;
  const auto c = small_config("demea");
  const std::string path = write_bundle(dir, c);
  auto net = make_network(c);
  const std::vector<float> z = {0.3f, -0.2f, 0.5f, 0.1f};
  at::NoGradGuard no_grad;
  const Vertices direct = nn::to_vertices(net->decode(at::tensor(z).unsqueeze(0)).vertices[0]);
  const auto model = Model::load(path);
  EXPECT_EQ(model->latent_size(), 4);
  EXPECT_TRUE(model->has_ed_graph());
  EXPECT_EQ(model->info().model, "demea");
  const Vertices loaded = model->decode(z);
  EXPECT_EQ((loaded - direct).cwiseAbs().maxCoeff(), 0.0);
  const auto encoded = model->encode(shape(1));
  EXPECT_EQ(encoded.size(), 4u);
  EXPECT_EQ(model->deformed_nodes(z).rows(), small_template().graph.num_nodes());
}

TEST(Bundle, UpAxisRoundTripsFromTheInfoOrTheDatasetElseReadsAsPlusY) {
  TempDir dir;
  const auto c = small_config("demea");
  BundleInfo stated;
  stated.up = {2, 1};
  stated.up_origin = "IQM convention";
  const auto model = Model::load(write_bundle(dir, c, stated));
  EXPECT_EQ(model->info().up, (UpDirection{2, 1}));
  EXPECT_EQ(model->info().up_origin, "IQM convention");

  // What a posed dataset records reaches the bundle through the trainer's copy of its provenance.
  BundleInfo from_dataset;
  from_dataset.dataset = {{"provenance", {{"up_axis", "-X"}, {"up_axis_origin", "file metadata"}}}};
  const std::string path = write_bundle(dir, c, from_dataset);
  EXPECT_EQ(TensorFile::load(path).metadata["up_axis"]["direction"], "-X");
  EXPECT_EQ(Model::load(path)->info().up, (UpDirection{0, -1}));
  EXPECT_EQ(Model::load(path)->info().up_origin, "file metadata");

  // A bundle written before up axes were recorded.
  TensorFile older = TensorFile::load(write_bundle(dir, c));
  EXPECT_EQ(older.metadata["up_axis"]["origin"], "not recorded");
  older.metadata.erase("up_axis");
  older.save(path);
  EXPECT_EQ(Model::load(path)->info().up, (UpDirection{1, 1}));
  older.metadata["up_axis"] = {{"direction", "sideways"}};
  older.save(path);
  try {
    Model::load(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("up_axis"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sideways"), std::string::npos) << e.what();
  }
}

// Every string of a bundle's metadata that is an absolute path, with where it is.
void collect_absolute_paths(const nlohmann::json& value, const std::string& pointer, std::vector<std::string>& found) {
  if (value.is_object())
    for (const auto& [key, child] : value.items()) collect_absolute_paths(child, pointer + "/" + key, found);
  else if (value.is_array())
    for (size_t i = 0; i < value.size(); ++i) collect_absolute_paths(value[i], pointer + "/" + std::to_string(i), found);
  else if (value.is_string() && std::filesystem::path(value.get<std::string>()).is_absolute())
    found.push_back(pointer + " = " + value.get<std::string>());
}

TEST(Bundle, ASharedCopyNamesNoFolderOfThisMachineAndKeepsTheWeights) {
  TempDir dir;
  const auto c = small_config("demea");
  BundleInfo info;
  info.dataset = {{"dir", "/home/someone/data/hand10k/"},
                  {"template", "/home/someone/data/hand10k/template.ply"},
                  {"name", "demea data hand"},
                  {"provenance", {{"seed", 1}, {"generator", "demea data hand"}}}};
  const std::string path = write_bundle(dir, c, info);
  const std::string shared = dir / "shared.demea";
  const auto changed = share_bundle(path, shared);
  EXPECT_EQ(changed, (std::vector<std::string>{"/dataset/dir", "/dataset/template"}));
  const TensorFile file = TensorFile::load(shared);
  EXPECT_EQ(file.metadata["dataset"]["dir"], "hand10k");
  EXPECT_EQ(file.metadata["dataset"]["template"], "template.ply");
  EXPECT_EQ(file.metadata["dataset"]["provenance"], info.dataset["provenance"]);
  std::vector<std::string> left;
  collect_absolute_paths(file.metadata, "", left);
  EXPECT_TRUE(left.empty()) << left.front();
  const std::vector<float> z = {0.3f, -0.2f, 0.5f, 0.1f};
  EXPECT_EQ((Model::load(shared)->decode(z) - Model::load(path)->decode(z)).cwiseAbs().maxCoeff(), 0.0);
  // Shared again: nothing left to change, the same bytes.
  const auto once = read_bytes(shared);
  EXPECT_TRUE(share_bundle(shared, shared).empty());
  EXPECT_EQ(read_bytes(shared), once);

  write_bytes(dir / "broken.demea", {'{', '}'});
  EXPECT_THROW(share_bundle(dir / "broken.demea", dir / "out.demea"), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "out.demea"));
}

// The demo models are installed on other machines: none may name a folder of the one that made
// them (bash resources/models/regenerate.sh passes each through demea bundle share).
TEST(Bundle, TheShippedModelsNameNoFolderOfTheMachineThatMadeThem) {
  int bundles = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(DEMEA_RESOURCE_DIR) + "/models")) {
    if (entry.path().extension() != ".demea") continue;
    ++bundles;
    std::vector<std::string> found;
    collect_absolute_paths(TensorFile::load(entry.path()).metadata, "", found);
    EXPECT_TRUE(found.empty()) << entry.path() << ": " << found.front();
  }
  EXPECT_GE(bundles, 10);
}

TEST(Bundle, RejectsNewerVersionTruncationAndNonFiniteWeights) {
  TempDir dir;
  const std::string path = write_bundle(dir, small_config("fca"));
  {
    TensorFile file = TensorFile::load(path);
    file.metadata["format_version"] = 2;
    file.save(dir / "newer.demea");
    try {
      Model::load(dir / "newer.demea");
      FAIL() << "a newer bundle loaded";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("newer"), std::string::npos) << e.what();
    }
  }
  {
    auto bytes = read_bytes(path);
    bytes.resize(bytes.size() / 2);
    write_bytes(dir / "truncated.demea", bytes);
    EXPECT_THROW(Model::load(dir / "truncated.demea"), Error);
  }
  {
    TensorFile file = TensorFile::load(path);
    auto weights = file.get_floats("weights.decoder_fc.bias");
    weights[0] = std::nanf("");
    file.put_floats("weights.decoder_fc.bias", weights, {static_cast<int64_t>(weights.size())});
    file.save(dir / "nan.demea");
    EXPECT_THROW(Model::load(dir / "nan.demea"), Error);
  }
  {
    TensorFile file = TensorFile::load(path);
    file.put_floats("weights.decoder_fc.bias", {1.0f, 2.0f}, {2});
    file.save(dir / "shape.demea");
    EXPECT_THROW(Model::load(dir / "shape.demea"), Error);
  }
}

TEST(Model, SolveHandlesMovesTheDraggedNodeTowardsItsTarget) {
  TempDir dir;
  const auto model = Model::load(write_bundle(dir, small_config("demea")));
  const std::vector<float> start = {0.1f, 0.2f, 0.3f, 0.4f};
  const Vertices before = model->deformed_nodes(start);
  NodeHandle handle{5, before.row(5).transpose() + Eigen::Vector3d(0.05, 0.0, 0.0)};
  // An untrained 4-dimensional decoder cannot reach every target; it must get clearly closer.
  const auto solved = model->solve_handles(start, {handle}, 30, 1e-9);
  const Vertices after = model->deformed_nodes(solved);
  EXPECT_LT((after.row(5).transpose() - handle.target).norm(), 0.8 * (before.row(5).transpose() - handle.target).norm());
}

// --- training --------------------------------------------------------------------------------

TEST(Training, ResumeContinuesTheLossCurveExactly) {
  TempDir dir;
  const std::string data = write_dataset(dir);
  TrainOptions options;
  options.network = small_config("demea");
  options.learning_rate = 1e-3;
  options.epochs = 3;
  const auto full = train_model(data, small_template(), dir / "full.demea", options);
  EXPECT_EQ(full.epochs_run, 3);
  options.epochs = 2;
  train_model(data, small_template(), dir / "part.demea", options);
  options.epochs = 3;
  options.resume = true;
  const auto resumed = train_model(data, small_template(), dir / "part.demea", options);
  EXPECT_EQ(resumed.epochs_run, 1);
  const auto a = Model::load(dir / "full.demea"), b = Model::load(dir / "part.demea");
  ASSERT_EQ(a->info().training_curve.size(), 3u);
  EXPECT_EQ(a->info().training_curve, b->info().training_curve);
  EXPECT_EQ(a->info().test_errors, b->info().test_errors);
  EXPECT_TRUE(fs::exists(loss_curve_path(dir / "full.demea")));
  EXPECT_TRUE(fs::exists(checkpoint_path(dir / "full.demea")));
  const auto evaluated = evaluate_model(dir / "full.demea", data);
  EXPECT_NEAR(evaluated["mean"].get<double>(), a->info().test_errors["mean"].get<double>(), 1e-12);
  EXPECT_EQ(evaluated["samples"].get<int>(), 3);
  const auto& artifacts = evaluated["artifacts"];
  EXPECT_EQ(artifacts["per_sample"]["edge_change_p99"].size(), 3u);
  EXPECT_GE(artifacts["edge_change_max"].get<double>(), artifacts["edge_change_p99"].get<double>());
  EXPECT_GT(artifacts["normal_deviation_p95_deg"].get<double>(), 0.0);
  EXPECT_FALSE(a->info().test_errors["artifacts"].contains("per_sample")) << "the bundle keeps the summary only";
  EXPECT_EQ(evaluated["units"].get<std::string>(), "m");
}

TEST(Evaluation, ARegionOfTheWholeMeshGivesTheWholeMeshFiguresAndASmallerOneItsOwn) {
  TempDir dir;
  const std::string data = write_dataset(dir);
  TrainOptions options;
  options.network = small_config("demea");
  options.epochs = 1;
  train_model(data, small_template(), dir / "m.demea", options);
  Dataset dataset = Dataset::open(data);
  DatasetMeta meta = dataset.meta();
  const int vertices = small_template().mesh.num_vertices();
  for (int v = 0; v < vertices; ++v) meta.regions["all"].push_back(v);
  meta.regions["first"] = {0, 1, 2, 3, 4, 5, 6, 7};
  write_dataset_files(data, small_template().mesh, meta);
  const auto e = evaluate_model(dir / "m.demea", data);
  const auto& all = e["regions"]["all"];
  EXPECT_EQ(all["vertices"].get<int>(), vertices);
  EXPECT_EQ(all["faces"].get<int>(), small_template().mesh.num_faces());
  EXPECT_NEAR(all["mean"].get<double>(), e["mean"].get<double>(), 1e-9);
  EXPECT_DOUBLE_EQ(all["edge_change_max"].get<double>(), e["artifacts"]["edge_change_max"].get<double>());
  EXPECT_DOUBLE_EQ(all["normal_deviation_p95_deg"].get<double>(), e["artifacts"]["normal_deviation_p95_deg"].get<double>());
  const auto& first = e["regions"]["first"];
  EXPECT_EQ(first["vertices"].get<int>(), 8);
  EXPECT_EQ(first["faces"].get<int>(), faces_within(small_template().mesh.F, meta.regions["first"]).rows());
  EXPECT_LE(first["edge_change_max"].get<double>(), all["edge_change_max"].get<double>());
  EXPECT_NE(first["mean"].get<double>(), all["mean"].get<double>());
}

}  // namespace

namespace {

TEST(Training, StepsBecomeWholeEpochsAndPatienceEndsAPlateau) {
  TempDir dir;
  const std::string data = write_dataset(dir, 24);
  const auto train_samples = static_cast<long long>(Dataset::open(data).training_indices().size());
  TrainOptions options;
  options.network = small_config("demea");
  options.batch_size = 4;
  const long long per_epoch = (train_samples + 3) / 4;
  options.steps = 2 * per_epoch + 1;  // reached in the third epoch
  const auto stepped = train_model(data, small_template(), dir / "steps.demea", options);
  EXPECT_EQ(stepped.epochs_run, 3);
  const auto bundle = Model::load(dir / "steps.demea");
  EXPECT_EQ(bundle->info().hyper_parameters["steps"].get<long long>(), 3 * per_epoch);
  EXPECT_TRUE(bundle->info().test_errors.contains("fit_floor")) << "a DEMEA bundle carries its graph's fit floor";
  EXPECT_GE(bundle->info().test_errors["fit_floor"]["mean_error"].get<double>(), 0.0);

  // A learning rate of zero never improves on the first epoch: two more epochs, then it stops.
  options.steps = 0;
  options.epochs = 10;
  options.learning_rate = 0;
  options.patience = 2;
  EXPECT_EQ(train_model(data, small_template(), dir / "plateau.demea", options).epochs_run, 3);
}

TEST(Training, TheLinearScheduleFallsOverTheBudgetAndTheConstantOneStays) {
  TempDir dir;
  const std::string data = write_dataset(dir, 24);
  TrainOptions options;
  options.network = small_config("demea");
  options.batch_size = 4;
  options.epochs = 10000;
  options.minutes = 0.05;  // 3 s
  options.learning_rate = 1e-3;
  const auto rates = [&](const std::string& name) {
    train_model(data, small_template(), dir / name, options);
    std::vector<double> curve;
    const auto model = Model::load(dir / name);
    for (const auto& entry : model->info().training_curve) curve.push_back(entry.at("learning_rate"));
    return curve;
  };
  for (double rate : rates("constant.demea")) EXPECT_EQ(rate, 1e-3);
  options.schedule = LearningRateSchedule::LinearOverBudget;
  const auto falling = rates("linear.demea");
  ASSERT_GE(falling.size(), 3u) << "a 3 s budget runs several epochs of 24 samples";
  EXPECT_GT(falling.front(), 0.8e-3);
  EXPECT_LE(falling.front(), 1e-3);
  for (size_t i = 1; i < falling.size(); ++i) EXPECT_LE(falling[i], falling[i - 1]) << "epoch " << i + 1;
  EXPECT_LT(falling.back(), 0.5e-3) << "the last epochs start in the budget's second half";
  EXPECT_GE(falling.back(), 0.02e-3);
  EXPECT_EQ(Model::load(dir / "linear.demea")->info().hyper_parameters["learning_rate_schedule"], "linear-over-budget");
  // Without a time budget the epochs are the budget: 4 epochs run at 4/4, 3/4, 2/4 and 1/4.
  options.minutes = 0;
  options.epochs = 4;
  const auto by_epochs = rates("epochs.demea");
  ASSERT_EQ(by_epochs.size(), 4u);
  for (size_t i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(by_epochs[i], 1e-3 * (4.0 - static_cast<double>(i)) / 4.0);

  // A plateau ends a falling-rate run only once the rate is down to half: with a rate of zero
  // nothing improves after epoch 1, and of 10 epochs the 7th is the first to start below half.
  options.epochs = 10;
  options.learning_rate = 0;
  options.patience = 2;
  EXPECT_EQ(train_model(data, small_template(), dir / "plateau.demea", options).epochs_run, 6);
  EXPECT_EQ(parse_schedule("constant"), LearningRateSchedule::Constant);
  EXPECT_THROW(parse_schedule("cosine"), Error);
}

}  // namespace
