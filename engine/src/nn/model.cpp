// demea::Model: the plain C++ face of a bundle; all torch stays in here.
#include "demea/model.hpp"

#include <c10/util/Exception.h>

#include <Eigen/Dense>
#include <cmath>

#include "demea/error.hpp"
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

Vertices Model::decode(const std::vector<float>& latent) const { return decode_batch({latent}).front(); }

std::vector<Vertices> Model::decode_batch(const std::vector<std::vector<float>>& latents) const {
  if (latents.empty()) return {};
  at::NoGradGuard no_grad;
  auto out = impl_->bundle.network->decode(impl_->latent_tensor(latents)).vertices;
  std::vector<Vertices> meshes;
  for (int64_t b = 0; b < out.size(0); ++b) meshes.push_back(nn::to_vertices(out[b]));
  return meshes;
}

std::vector<float> Model::encode(const Vertices& mesh) const {
  const int n = impl_->bundle.mesh_template.mesh.num_vertices();
  if (mesh.rows() != n)
    throw Error(impl_->path, "the mesh has " + std::to_string(mesh.rows()) + " vertices, the model's template " +
                                 std::to_string(n));
  if (!mesh.allFinite()) throw Error(impl_->path, "the mesh holds a non-finite coordinate");
  at::NoGradGuard no_grad;
  auto z = impl_->bundle.network->encode(nn::to_tensor(mesh).unsqueeze(0))[0].contiguous();
  return std::vector<float>(z.data_ptr<float>(), z.data_ptr<float>() + z.numel());
}

Vertices Model::deformed_nodes(const std::vector<float>& latent) const {
  if (!has_ed_graph()) throw Error(impl_->path, "model '" + info().model + "' has no ED graph");
  at::NoGradGuard no_grad;
  return nn::to_vertices(impl_->bundle.network->decode_nodes(impl_->latent_tensor({latent}))[0]);
}

std::vector<float> Model::solve_handles(const std::vector<float>& start, const std::vector<NodeHandle>& handles,
                                        int iterations, double regularisation) const {
  impl_->latent_tensor({start});  // validates size and values
  if (handles.empty() || iterations <= 0) return start;
  const int limit = has_ed_graph() ? mesh_template().graph.num_nodes() : mesh_template().mesh.num_vertices();
  std::vector<int64_t> ids;
  Eigen::VectorXd target(static_cast<Eigen::Index>(3 * handles.size()));
  for (size_t h = 0; h < handles.size(); ++h) {
    if (handles[h].node < 0 || handles[h].node >= limit)
      throw Error(impl_->path, "handle node " + std::to_string(handles[h].node) + " is out of range");
    if (!handles[h].target.allFinite()) throw Error(impl_->path, "handle target is not finite");
    ids.push_back(handles[h].node);
    target.segment<3>(static_cast<Eigen::Index>(3 * h)) = handles[h].target;
  }
  const auto id_tensor = at::tensor(ids, at::kLong);
  const auto residual_count = static_cast<int64_t>(3 * handles.size());
  const int dims = latent_size();
  const Eigen::VectorXd start_z = Eigen::Map<const Eigen::VectorXf>(start.data(), dims).cast<double>();

  auto positions_at = [&](const Eigen::VectorXd& z) {
    at::NoGradGuard no_grad;
    auto zt = at::from_blob(const_cast<double*>(z.data()), {1, dims}, at::kDouble).to(at::kFloat);
    auto p = impl_->network().handle_positions(zt, id_tensor).to(at::kDouble).contiguous().view(-1);
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(p.data_ptr<double>(), residual_count));
  };
  auto cost_of = [&](const Eigen::VectorXd& z, const Eigen::VectorXd& p) {
    return (p - target).squaredNorm() + regularisation * (z - start_z).squaredNorm();
  };
  auto jacobian_at = [&](const Eigen::VectorXd& z) {
    auto zt = at::from_blob(const_cast<double*>(z.data()), {1, dims}, at::kDouble).to(at::kFloat);
    auto g = impl_->network().handle_jacobian(zt, id_tensor).to(at::kDouble).contiguous();
    return Eigen::MatrixXd(Eigen::Map<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(
        g.data_ptr<double>(), residual_count, dims));
  };

  // Levenberg-Marquardt on the regularised least-squares problem.
  Eigen::VectorXd z = start_z;
  Eigen::VectorXd p = positions_at(z);
  double cost = cost_of(z, p), damping = -1;
  for (int it = 0; it < iterations; ++it) {
    const Eigen::MatrixXd J = jacobian_at(z);
    Eigen::MatrixXd normal = J.transpose() * J;
    normal.diagonal().array() += regularisation;
    const Eigen::VectorXd gradient = J.transpose() * (p - target) + regularisation * (z - start_z);
    if (damping < 0) damping = 1e-3 * std::max(1e-12, normal.diagonal().mean());
    bool improved = false;
    for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal().array() += damping;
      const Eigen::VectorXd step = damped.ldlt().solve(-gradient);
      const Eigen::VectorXd candidate = z + step;
      const Eigen::VectorXd candidate_p = positions_at(candidate);
      const double candidate_cost = cost_of(candidate, candidate_p);
      if (std::isfinite(candidate_cost) && candidate_cost < cost) {
        z = candidate;
        p = candidate_p;
        cost = candidate_cost;
        damping = std::max(1e-12, damping / 3);
        improved = true;
      } else {
        damping *= 4;
      }
    }
    if (!improved) break;
  }
  std::vector<float> out(static_cast<size_t>(dims));
  for (int d = 0; d < dims; ++d) out[static_cast<size_t>(d)] = static_cast<float>(z(d));
  return out;
}

}  // namespace demea
