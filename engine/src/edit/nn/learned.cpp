#include "demea/edit/learned.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "demea/edit/node_transforms.hpp"
#include "demea/core/error.hpp"

namespace demea::edit {

namespace {

Eigen::VectorXd to_double(const std::vector<float>& z) {
  return Eigen::Map<const Eigen::VectorXf>(z.data(), static_cast<Eigen::Index>(z.size())).cast<double>();
}

std::vector<float> to_float(const Eigen::VectorXd& z) {
  std::vector<float> out(static_cast<size_t>(z.size()));
  for (Eigen::Index d = 0; d < z.size(); ++d) out[static_cast<size_t>(d)] = static_cast<float>(z(d));
  return out;
}

double safe_std(double s) { return s > 0 && std::isfinite(s) ? s : 1.0; }

}  // namespace

std::vector<float> solve_latent_least_squares(const Model& model, const LatentLeastSquares& problem,
                                              const std::vector<float>& start, int max_iterations,
                                              LatentSolveReport* report, LatentLinearisation* carried) {
  const int dims = model.latent_size();
  if (static_cast<int>(start.size()) != dims)
    throw Error("latent has " + std::to_string(start.size()) + " values, the model expects " + std::to_string(dims));
  if (problem.targets.size() != 3 * static_cast<Eigen::Index>(problem.nodes.size()))
    throw Error("latent solve: " + std::to_string(problem.targets.size()) + " target coordinates for " +
                std::to_string(problem.nodes.size()) + " nodes");
  if (problem.center.size() != dims || problem.inverse_scale.size() != dims)
    throw Error("latent solve: the prior has the wrong size");
  LatentSolveReport local;
  LatentSolveReport& out = report ? *report : local;
  out = LatentSolveReport{};
  LatentLinearisation own;
  LatentLinearisation& linear = carried ? *carried : own;
  const auto rows = static_cast<Eigen::Index>(3 * problem.nodes.size());
  if (linear.nodes != problem.nodes || linear.jacobian.rows() != rows || linear.jacobian.cols() != dims) {
    linear.nodes = problem.nodes;
    linear.jacobian.resize(0, 0);
  }
  Eigen::VectorXd z = to_double(start);
  const double wh = problem.handle_weight, wp = problem.prior_weight;
  const Eigen::VectorXd prior_diagonal = wp * problem.inverse_scale.array().square();
  auto cost_of = [&](const Eigen::VectorXd& latent, const Eigen::VectorXd& p) {
    const double handles = problem.nodes.empty() ? 0.0 : wh * (p - problem.targets).squaredNorm();
    return handles + wp * ((latent - problem.center).array() * problem.inverse_scale.array()).matrix().squaredNorm();
  };
  auto positions_at = [&](const Eigen::VectorXd& latent) {
    return problem.nodes.empty() ? Eigen::VectorXd() : model.handle_positions(to_float(latent), problem.nodes);
  };
  auto evaluate_jacobian = [&] {
    linear.jacobian = model.handle_jacobian(to_float(z), problem.nodes);
    linear.exact = true;
    ++out.jacobians;
  };
  Eigen::VectorXd p = positions_at(z);
  double cost = cost_of(z, p), damping = -1;
  linear.exact = false;  // a carried Jacobian belongs to an earlier latent
  const bool has_handles = !problem.nodes.empty();
  for (int it = 0; it < max_iterations; ++it) {
    if (has_handles && linear.jacobian.size() == 0) evaluate_jacobian();
    Eigen::MatrixXd normal = prior_diagonal.asDiagonal();
    Eigen::VectorXd gradient = prior_diagonal.cwiseProduct(z - problem.center);
    if (has_handles) {
      const Eigen::MatrixXd& J = linear.jacobian;
      normal.noalias() += wh * J.transpose() * J;
      gradient.noalias() += wh * J.transpose() * (p - problem.targets);
    }
    if (damping < 0) damping = 1e-3 * std::max(1e-12, normal.diagonal().mean());
    bool improved = false, stalled = false;
    for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal().array() += damping;
      const Eigen::VectorXd step = damped.ldlt().solve(-gradient);
      const Eigen::VectorXd candidate = z + step;
      const Eigen::VectorXd candidate_p = positions_at(candidate);
      const double candidate_cost = cost_of(candidate, candidate_p);
      if (std::isfinite(candidate_cost) && candidate_cost < cost) {
        // The linear model's reduction, for the gain ratio: -(2 g.s + s^T N s) with cost = |f|^2.
        const double predicted = -(2 * gradient.dot(step) + step.dot(normal * step));
        const bool poor = predicted > 0 && cost - candidate_cost < 0.25 * predicted;
        if (has_handles && poor) {
          linear.jacobian.resize(0, 0);  // evaluate it at the new latent before it is used again
        } else if (has_handles && step.squaredNorm() > 0) {
          // Broyden: the carried Jacobian now maps this step to the change it really caused.
          linear.jacobian += (candidate_p - p - linear.jacobian * step) * step.transpose() / step.squaredNorm();
          linear.exact = false;
        }
        stalled = cost - candidate_cost < 1e-9 * cost;
        z = candidate;
        p = candidate_p;
        cost = candidate_cost;
        damping = std::max(1e-12, damping / 3);
        improved = true;
        ++out.iterations;
      } else if (has_handles && !linear.exact) {
        linear.jacobian.resize(0, 0);  // a stale Jacobian failed: evaluate it and try again
        break;
      } else {
        damping *= 4;
      }
    }
    if (improved && stalled) break;
    if (!improved && linear.jacobian.size() == 0) {
      --it;  // the retry with the exact Jacobian is not a new step
      continue;
    }
    if (!improved) break;
  }
  out.cost = cost;
  return to_float(z);
}

std::vector<float> solve_latent(const Model& model, const std::vector<Handle>& handles,
                                const std::vector<float>& start, const LatentSolveOptions& options,
                                LatentSolveReport* report, LatentLinearisation* carried) {
  validate_handles(handles, model.handle_count(), "learned solve");
  const int dims = model.latent_size();
  const LatentStats& stats = model.latent_stats();
  LatentLeastSquares problem;
  problem.targets.resize(3 * static_cast<Eigen::Index>(handles.size()));
  for (size_t h = 0; h < handles.size(); ++h) {
    problem.nodes.push_back(handles[h].node);
    problem.targets.segment<3>(3 * static_cast<Eigen::Index>(h)) = handles[h].target;
  }
  problem.center = Eigen::VectorXd::Zero(dims);
  problem.inverse_scale = Eigen::VectorXd::Ones(dims);
  for (int d = 0; d < dims; ++d) {
    if (static_cast<int>(stats.mean.size()) == dims) problem.center(d) = stats.mean[static_cast<size_t>(d)];
    if (static_cast<int>(stats.std.size()) == dims) problem.inverse_scale(d) = 1.0 / safe_std(stats.std[static_cast<size_t>(d)]);
  }
  double unit = options.length_unit;
  if (!(unit > 0)) unit = 0.01 * bounding_box_diagonal(model.mesh_template().mesh.V);
  if (!(unit > 0)) unit = 1.0;
  problem.handle_weight = 1.0 / (unit * unit);
  problem.prior_weight = options.prior_weight;
  if (!(options.prior_weight >= 0) || !std::isfinite(options.prior_weight))
    throw Error("the prior weight must be a finite number >= 0");
  return solve_latent_least_squares(model, problem, start, options.max_iterations, report, carried);
}

double mahalanobis_radius(const LatentStats& stats, const std::vector<float>& latent) {
  double sum = 0;
  for (size_t d = 0; d < latent.size(); ++d) {
    const double mean = d < stats.mean.size() ? stats.mean[d] : 0.0;
    const double s = d < stats.std.size() ? safe_std(stats.std[d]) : 1.0;
    sum += std::pow((latent[d] - mean) / s, 2);
  }
  return std::sqrt(sum);
}

}  // namespace demea::edit
