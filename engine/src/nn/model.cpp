// demea::Model: the plain C++ face of a bundle; all torch stays in here.
#include "demea/nn/model.hpp"

#include <c10/util/Exception.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>

#include "demea/edit/learned.hpp"
#include "demea/core/error.hpp"
#include "core/openmp_threads.hpp"
#include "demea/io/tensor_file.hpp"
#include "nn/batch_shards.hpp"
#include "nn/bundle.hpp"

namespace demea {

struct Model::Impl {
  nn::LoadedBundle bundle;
  std::string path;

  at::Tensor latent_tensor(const std::vector<std::vector<float>>& latents) const {
    const auto size = static_cast<size_t>(bundle.content.network.latent);
    auto z = at::empty({static_cast<int64_t>(latents.size()), static_cast<int64_t>(size)}, at::kFloat);
    for (size_t b = 0; b < latents.size(); ++b) {
      if (latents[b].size() != size)
        throw Error(path, "latent has " + std::to_string(latents[b].size()) + " values, the model expects " +
                              std::to_string(size));
      for (float v : latents[b])
        if (!std::isfinite(v)) throw Error(path, "latent holds a non-finite value");
      std::copy(latents[b].begin(), latents[b].end(), z.data_ptr<float>() + b * size);
    }
    return z;
  }

  nn::AutoencoderImpl& network() const { return *const_cast<nn::Autoencoder&>(bundle.network); }
};

Model::Model() : impl_(std::make_unique<Impl>()) {}
Model::~Model() = default;

std::unique_ptr<Model> Model::load(const std::string& path) {
  std::unique_ptr<Model> model(new Model());
  model->impl_->bundle = nn::load_bundle(path);
  model->impl_->path = path;
  return model;
}

const BundleInfo& Model::info() const { return impl_->bundle.content.info; }
const MeshTemplate& Model::mesh_template() const { return impl_->bundle.mesh_template; }
const LatentStats& Model::latent_stats() const { return impl_->bundle.content.latent; }
int Model::latent_size() const { return impl_->bundle.content.network.latent; }
bool Model::has_ed_graph() const { return impl_->bundle.content.network.uses_edl(); }

Vertices Model::decode(const std::vector<float>& latent) const {
  // One latent decodes on one OpenMP thread: at two the batch-1 decoder measured 0.94x of one at
  // best (bench_nn), and 20-40 times slower while other threads kept the cores busy, its workers
  // spin-waiting (demea-studio --bench on the hand under load: decode 22.6 ms, 0.35 ms on one).
  OpenMpThreads one_thread(1);
  return decode_batch({latent}).front();
}

std::vector<Vertices> Model::decode_batch(const std::vector<std::vector<float>>& latents) const {
  if (latents.empty()) return {};
  at::NoGradGuard no_grad;
  auto& network = impl_->bundle.network;
  auto out = nn::map_shards(impl_->latent_tensor(latents),
                            [&](const at::Tensor& part) { return network->decode(part).vertices; });
  std::vector<Vertices> meshes;
  for (int64_t b = 0; b < out.size(0); ++b) meshes.push_back(nn::to_vertices(out[b]));
  return meshes;
}

std::vector<float> Model::encode(const Vertices& mesh) const { return encode_batch({mesh}).front(); }

std::vector<std::vector<float>> Model::encode_batch(const std::vector<Vertices>& meshes) const {
  if (meshes.empty()) return {};
  const int n = impl_->bundle.mesh_template.mesh.num_vertices();
  std::vector<at::Tensor> inputs;
  for (const Vertices& mesh : meshes) {
    if (mesh.rows() != n)
      throw Error(impl_->path, "the mesh has " + std::to_string(mesh.rows()) + " vertices, the model's template " +
                                   std::to_string(n));
    if (!mesh.allFinite()) throw Error(impl_->path, "the mesh holds a non-finite coordinate");
    inputs.push_back(nn::to_tensor(mesh));
  }
  at::NoGradGuard no_grad;
  const auto z = impl_->bundle.network->encode(at::stack(inputs)).contiguous();
  std::vector<std::vector<float>> latents;
  for (int64_t b = 0; b < z.size(0); ++b)
    latents.emplace_back(z[b].data_ptr<float>(), z[b].data_ptr<float>() + z.size(1));
  return latents;
}

Vertices Model::deformed_nodes(const std::vector<float>& latent) const {
  if (!has_ed_graph()) throw Error(impl_->path, "model '" + info().model + "' has no ED graph");
  at::NoGradGuard no_grad;
  return nn::to_vertices(impl_->bundle.network->decode_nodes(impl_->latent_tensor({latent}))[0]);
}

int Model::handle_count() const {
  return has_ed_graph() ? mesh_template().graph.num_nodes() : mesh_template().mesh.num_vertices();
}

namespace {

at::Tensor node_ids(const std::vector<int>& nodes, int limit, const std::string& path) {
  std::vector<int64_t> ids;
  for (int n : nodes) {
    if (n < 0 || n >= limit)
      throw Error(path, "handle node " + std::to_string(n) + " is out of range (" + std::to_string(limit) + " nodes)");
    ids.push_back(n);
  }
  return at::tensor(ids, at::kLong);
}

Eigen::VectorXd to_eigen(const at::Tensor& t) {
  auto d = t.to(at::kDouble).contiguous().view(-1);
  return Eigen::Map<const Eigen::VectorXd>(d.data_ptr<double>(), d.numel());
}

}  // namespace

Eigen::VectorXd Model::handle_positions(const std::vector<float>& latent, const std::vector<int>& nodes) const {
  const auto z = impl_->latent_tensor({latent});
  const auto ids = node_ids(nodes, handle_count(), impl_->path);
  if (nodes.empty()) return {};
  at::NoGradGuard no_grad;
  return to_eigen(impl_->network().handle_positions(z, ids));
}

Eigen::MatrixXd Model::handle_jacobian(const std::vector<float>& latent, const std::vector<int>& nodes,
                                       Eigen::VectorXd* positions) const {
  const auto z = impl_->latent_tensor({latent});
  const auto ids = node_ids(nodes, handle_count(), impl_->path);
  const auto rows = static_cast<Eigen::Index>(3 * nodes.size());
  if (positions) *positions = handle_positions(latent, nodes);
  if (nodes.empty()) return Eigen::MatrixXd(0, latent_size());
  auto g = impl_->network().handle_jacobian(z, ids).to(at::kDouble).contiguous();
  return Eigen::Map<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(g.data_ptr<double>(), rows, latent_size());
}

std::vector<float> Model::solve_handles(const std::vector<float>& start, const std::vector<NodeHandle>& handles,
                                        int iterations, double regularisation) const {
  impl_->latent_tensor({start});  // validates size and values
  if (handles.empty() || iterations <= 0) return start;
  edit::LatentLeastSquares problem;
  problem.targets.resize(static_cast<Eigen::Index>(3 * handles.size()));
  for (size_t h = 0; h < handles.size(); ++h) {
    if (!handles[h].target.allFinite()) throw Error(impl_->path, "handle target is not finite");
    problem.nodes.push_back(handles[h].node);
    problem.targets.segment<3>(static_cast<Eigen::Index>(3 * h)) = handles[h].target;
  }
  problem.center = Eigen::Map<const Eigen::VectorXf>(start.data(), latent_size()).cast<double>();
  problem.inverse_scale = Eigen::VectorXd::Ones(latent_size());
  problem.prior_weight = regularisation;
  return edit::solve_latent_least_squares(*this, problem, start, iterations);
}

namespace {

// Replaces each absolute path string under `value` by its last component, recording where.
void strip_machine_paths(nlohmann::json& value, const std::string& pointer, std::vector<std::string>& changed) {
  if (value.is_object()) {
    for (auto& [key, child] : value.items()) strip_machine_paths(child, pointer + "/" + key, changed);
  } else if (value.is_array()) {
    for (size_t i = 0; i < value.size(); ++i) strip_machine_paths(value[i], pointer + "/" + std::to_string(i), changed);
  } else if (value.is_string()) {
    std::filesystem::path path = std::filesystem::path(value.get<std::string>()).lexically_normal();
    if (!path.is_absolute()) return;
    if (!path.has_filename()) path = path.parent_path();  // "/data/hand10k/" names hand10k
    value = path.filename().string();
    changed.push_back(pointer);
  }
}

}  // namespace

std::vector<std::string> share_bundle(const std::string& path, const std::string& out) {
  Model::load(path);  // refuses anything that is not a valid bundle, naming the file
  TensorFile file = TensorFile::load(path);
  std::vector<std::string> changed;
  strip_machine_paths(file.metadata, "", changed);
  file.save(out);
  return changed;
}

}  // namespace demea
