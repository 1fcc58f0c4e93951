#pragma once
// The learned solver: a latent code whose decoded graph meets the handles and pins, kept near the
// training distribution by a Mahalanobis prior. Levenberg-Marquardt with the network's exact
// handle Jacobian (Model::handle_jacobian). Model::solve_handles runs the same iteration.
#include <vector>

#include "demea/edit/handles.hpp"
#include "demea/nn/model.hpp"

namespace demea::edit {

// Default weight of the prior. The cost is
//   sum_h |p_h(z) - q_h|^2 / u^2 + w sum_d ((z_d - mean_d) / std_d)^2,   u = 1% of the template's
// bounding-box diagonal,
// i.e. the MAP estimate under the prior N(mean, diag std^2) of the training latents (the bundle's
// latent statistics) and isotropic Gaussian handle noise of std u / sqrt(w): w trades w squared
// standard deviations of latent motion against a squared handle residual of 1% of the model.
// w = 5 is the smallest of the weights measured (0.01, 0.1, 1, 2, 3, 5, 10) for which 100 random
// one-node drags of 5-15% of the diagonal on the demo hand (tests/tools/edit_plausibility) all
// ended inside the prior's 99% radius and within the edge distortion of the worst of 1000 poses
// decoded from the prior; at w = 1, 14 of 100 left that radius (up to 6.0, the crumpling issue 11
// reports). The learned solve then follows a median 20% of such a drag on its own; the hybrid
// solver meets the rest with free ED.
constexpr double kDefaultPriorWeight = 5.0;

struct LatentSolveOptions {
  double prior_weight = kDefaultPriorWeight;
  int max_iterations = 20;  // Levenberg-Marquardt steps
  // The handle length unit u; 0 means 1% of the template's bounding-box diagonal.
  double length_unit = 0.0;
};

struct LatentSolveReport {
  int iterations = 0;  // accepted steps
  int jacobians = 0;   // exact Jacobian evaluations (Model::handle_jacobian)
  double cost = 0.0;   // final value of the cost above
};

// The handle Jacobian carried from one solve to the next while the handle set stays the same (the
// mouse moves of one drag). The exact Jacobian costs about 3 H decoder passes for H handles
// (measured 69 ms against 0.7 ms for one pass on a DFaust-sized model with 9 handles), while a
// move changes the latent little; so each step uses the carried matrix, corrected after every
// evaluated step by Broyden's rank-one update, and it is evaluated exactly again only when a step
// fails to lower the cost or achieves less than a quarter of the reduction it predicted
// (Madsen, Nielsen, Tingleff 2004, "Methods for non-linear least squares problems", 3.4).
struct LatentLinearisation {
  std::vector<int> nodes;    // the handle nodes it belongs to
  Eigen::MatrixXd jacobian;  // 3 H x D; empty: evaluate exactly
  bool exact = false;        // evaluated at the current latent and not updated since
};

// The least-squares problem behind both latent solvers:
//   handle_weight |p(z) - targets|^2 + prior_weight |(z - center) .* inverse_scale|^2
// with p the 3 H positions of `nodes` (Model::handle_positions).
struct LatentLeastSquares {
  std::vector<int> nodes;
  Eigen::VectorXd targets;                // 3 H, node-major xyz
  Eigen::VectorXd center, inverse_scale;  // D each
  double handle_weight = 1.0, prior_weight = 0.0;
};

// Levenberg-Marquardt from `start`: each step linearises the handle positions with
// Model::handle_jacobian, accepts a step only if the cost falls, and stops after max_iterations
// steps, when no damping finds a lower cost with the exact Jacobian, or when the cost falls by
// less than 1e-9 of itself. With `carried` (kept by the caller between solves), the Jacobian is
// reused and Broyden-updated as LatentLinearisation describes; a stale one never ends a solve,
// since a failed step evaluates it exactly and tries again. Throws demea::Error for sizes that
// disagree with the model.
std::vector<float> solve_latent_least_squares(const Model& model, const LatentLeastSquares& problem,
                                              const std::vector<float>& start, int max_iterations,
                                              LatentSolveReport* report = nullptr,
                                              LatentLinearisation* carried = nullptr);

// The learned solver: handles and pins (pins holding their targets, see hold_pins) on the graph
// nodes, the prior from model.latent_stats(), warm-started at `start`. Throws demea::Error for a
// handle out of range or a latent of the wrong size.
std::vector<float> solve_latent(const Model& model, const std::vector<Handle>& handles,
                                const std::vector<float>& start, const LatentSolveOptions& options = {},
                                LatentSolveReport* report = nullptr, LatentLinearisation* carried = nullptr);

// sqrt(sum_d ((z_d - mean_d) / std_d)^2) over the bundle's latent statistics (std 0 counts as 1).
double mahalanobis_radius(const LatentStats& stats, const std::vector<float>& latent);

}  // namespace demea::edit
