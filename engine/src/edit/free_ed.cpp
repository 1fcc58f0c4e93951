#include "demea/edit/free_ed.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "demea/error.hpp"
#include "edit/free_ed_terms.hpp"

namespace demea::edit {

namespace {

using Matrix12 = Eigen::Matrix<double, 12, 12>;

// Node l's translation and canonical position in normalised lengths.
Eigen::Vector3d scaled_row(const Eigen::Ref<const Eigen::RowVector3d>& row, double scale) {
  return row.transpose() / scale;
}

void check_transforms(const FreeEDProblem& problem, const NodeTransforms& x) {
  if (x.num_nodes() != problem.nodes.rows() || x.translation.rows() != problem.nodes.rows())
    throw Error("free ED: transforms for " + std::to_string(x.num_nodes()) + " nodes, the graph has " +
                std::to_string(problem.nodes.rows()));
}

std::vector<std::pair<int, int>> both_directions(const FreeEDProblem& problem) {
  std::vector<std::pair<int, int>> directed;
  for (Eigen::Index e = 0; e < problem.edges.rows(); ++e) {
    directed.emplace_back(problem.edges(e, 0), problem.edges(e, 1));
    directed.emplace_back(problem.edges(e, 1), problem.edges(e, 0));
  }
  return directed;
}

double model_scale(const FreeEDProblem& problem) {
  const double diagonal = bounding_box_diagonal(problem.vertices.rows() > 1 ? problem.vertices : problem.nodes);
  return diagonal > 0 ? diagonal : 1.0;
}

}  // namespace

Eigen::VectorXd free_ed_residuals(const FreeEDProblem& problem, const std::vector<Handle>& handles,
                                  const NodeTransforms& x, const FreeEDWeights& weights) {
  check_transforms(problem, x);
  const double s = model_scale(problem);
  const auto directed = both_directions(problem);
  const Eigen::Index nodes = problem.nodes.rows();
  Eigen::VectorXd f(6 * nodes + 3 * static_cast<Eigen::Index>(directed.size() + handles.size()));
  Eigen::Index row = 0;
  for (Eigen::Index l = 0; l < nodes; ++l, row += 6)
    f.segment<6>(row) = std::sqrt(weights.rot) * terms::rotation_term(x.linear.row(l).data()).residual;
  for (const auto& [l, m] : directed) {
    const auto term = terms::regularisation_term(x.linear.row(l).data(), scaled_row(problem.nodes.row(l), s),
                                                 scaled_row(x.translation.row(l), s), scaled_row(problem.nodes.row(m), s),
                                                 scaled_row(x.translation.row(m), s));
    f.segment<3>(row) = std::sqrt(weights.reg) * term.residual;
    row += 3;
  }
  for (const Handle& h : handles) {
    f.segment<3>(row) = std::sqrt(weights.con) * terms::constraint_residual(scaled_row(problem.nodes.row(h.node), s),
                                                                          scaled_row(x.translation.row(h.node), s),
                                                                          h.target / s);
    row += 3;
  }
  return f;
}

Eigen::SparseMatrix<double> free_ed_jacobian(const FreeEDProblem& problem, const std::vector<Handle>& handles,
                                             const NodeTransforms& x, const FreeEDWeights& weights) {
  check_transforms(problem, x);
  const double s = model_scale(problem);
  const auto directed = both_directions(problem);
  const Eigen::Index nodes = problem.nodes.rows();
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::Index row = 0;
  for (Eigen::Index l = 0; l < nodes; ++l, row += 6) {
    const auto term = terms::rotation_term(x.linear.row(l).data());
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 9; ++j)
        if (term.jacobian(i, j) != 0)
          entries.emplace_back(row + i, 12 * l + j, std::sqrt(weights.rot) * term.jacobian(i, j));
  }
  // Translations enter in normalised lengths, t / s: d residual / d t carries 1 / s.
  for (const auto& [l, m] : directed) {
    const auto term = terms::regularisation_term(x.linear.row(l).data(), scaled_row(problem.nodes.row(l), s),
                                                 scaled_row(x.translation.row(l), s), scaled_row(problem.nodes.row(m), s),
                                                 scaled_row(x.translation.row(m), s));
    const double w = std::sqrt(weights.reg);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 9; ++j)
        if (term.jacobian_from(i, j) != 0) entries.emplace_back(row + i, 12 * l + j, w * term.jacobian_from(i, j));
      entries.emplace_back(row + i, 12 * l + 9 + i, w / s);
      entries.emplace_back(row + i, 12 * m + 9 + i, -w / s);
    }
    row += 3;
  }
  for (const Handle& h : handles) {
    for (int i = 0; i < 3; ++i) entries.emplace_back(row + i, 12 * h.node + 9 + i, std::sqrt(weights.con) / s);
    row += 3;
  }
  Eigen::SparseMatrix<double> J(row, 12 * nodes);
  J.setFromTriplets(entries.begin(), entries.end());
  return J;
}

FreeEDSolver::FreeEDSolver(FreeEDProblem problem) : problem_(std::move(problem)) {
  const Eigen::Index nodes = problem_.nodes.rows();
  if (nodes == 0) throw Error("free ED: the graph has no nodes");
  if (problem_.skinning.nodes.rows() != problem_.vertices.rows())
    throw Error("free ED: skinning for " + std::to_string(problem_.skinning.nodes.rows()) + " vertices, the mesh has " +
                std::to_string(problem_.vertices.rows()));
  for (Eigen::Index e = 0; e < problem_.edges.rows(); ++e) {
    const int a = problem_.edges(e, 0), b = problem_.edges(e, 1);
    if (a < 0 || b < 0 || a >= nodes || b >= nodes || a == b)
      throw Error("free ED: graph edge " + std::to_string(e) + " (" + std::to_string(a) + ", " + std::to_string(b) +
                  ") is invalid for " + std::to_string(nodes) + " nodes");
  }
  scale_ = model_scale(problem_);
  directed_edges_ = both_directions(problem_);
  build_pattern();
}

void FreeEDSolver::set_base(const Vertices& vertices, const Vertices& nodes) {
  if (vertices.rows() != problem_.vertices.rows() || nodes.rows() != problem_.nodes.rows())
    throw Error("free ED: a new base of " + std::to_string(vertices.rows()) + " vertices and " +
                std::to_string(nodes.rows()) + " nodes for a solver of " + std::to_string(problem_.vertices.rows()) +
                " and " + std::to_string(problem_.nodes.rows()));
  problem_.vertices = vertices;
  problem_.nodes = nodes;
  scale_ = model_scale(problem_);
}

void FreeEDSolver::build_pattern() {
  const int nodes = static_cast<int>(problem_.nodes.rows());
  block_nodes_.clear();
  for (int l = 0; l < nodes; ++l) block_nodes_.emplace_back(l, l);
  for (Eigen::Index e = 0; e < problem_.edges.rows(); ++e) {
    const int a = problem_.edges(e, 0), b = problem_.edges(e, 1);
    block_nodes_.emplace_back(std::max(a, b), std::min(a, b));
  }
  // A graph may list an edge twice; one block serves both.
  std::sort(block_nodes_.begin() + nodes, block_nodes_.end());
  block_nodes_.erase(std::unique(block_nodes_.begin() + nodes, block_nodes_.end()), block_nodes_.end());

  std::vector<Eigen::Triplet<double>> pattern;
  for (const auto& [r, c] : block_nodes_)
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j)
        if (r != c || i >= j) pattern.emplace_back(12 * r + i, 12 * c + j, 1.0);
  normal_.resize(12 * nodes, 12 * nodes);
  normal_.setFromTriplets(pattern.begin(), pattern.end());
  normal_.makeCompressed();

  auto value_index = [&](int row, int col) {
    const int* begin = normal_.innerIndexPtr() + normal_.outerIndexPtr()[col];
    const int* end = normal_.innerIndexPtr() + normal_.outerIndexPtr()[col + 1];
    return static_cast<int>(std::lower_bound(begin, end, row) - normal_.innerIndexPtr());
  };
  block_offsets_.assign(block_nodes_.size(), std::vector<int>(144, -1));
  for (size_t b = 0; b < block_nodes_.size(); ++b) {
    const auto [r, c] = block_nodes_[b];
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j)
        if (r != c || i >= j) block_offsets_[b][static_cast<size_t>(12 * i + j)] = value_index(12 * r + i, 12 * c + j);
  }
  cholesky_.analyzePattern(normal_);
  ++analyses_;
}

// Fills normal_'s values with the lower triangle of J^T J at x and gradient with J^T f, in
// normalised lengths (unknowns: A_l and t_l / s).
void FreeEDSolver::assemble(const std::vector<Handle>& handles, const NodeTransforms& x, const FreeEDWeights& weights,
                            Eigen::VectorXd& gradient) {
  const int nodes = static_cast<int>(problem_.nodes.rows());
  std::vector<Matrix12> blocks(block_nodes_.size(), Matrix12::Zero());
  gradient.setZero(12 * nodes);
  for (int l = 0; l < nodes; ++l) {
    const auto term = terms::rotation_term(x.linear.row(l).data());
    blocks[static_cast<size_t>(l)].topLeftCorner<9, 9>() += weights.rot * term.jacobian.transpose() * term.jacobian;
    gradient.segment<9>(12 * l) += weights.rot * term.jacobian.transpose() * term.residual;
  }
  // The edge block of (max, min) sits after the node blocks, found by binary search once per edge.
  auto edge_block = [&](int a, int b) {
    const auto key = std::make_pair(std::max(a, b), std::min(a, b));
    return static_cast<size_t>(std::lower_bound(block_nodes_.begin() + nodes, block_nodes_.end(), key) -
                               block_nodes_.begin());
  };
  Eigen::Matrix<double, 3, 12> to;  // d residual / d (A_m, t_m) = (0, -I)
  to.setZero();
  to.rightCols<3>() = -Eigen::Matrix3d::Identity();
  for (const auto& [l, m] : directed_edges_) {
    const auto term = terms::regularisation_term(x.linear.row(l).data(), scaled_row(problem_.nodes.row(l), scale_),
                                                 scaled_row(x.translation.row(l), scale_),
                                                 scaled_row(problem_.nodes.row(m), scale_),
                                                 scaled_row(x.translation.row(m), scale_));
    const auto& from = term.jacobian_from;
    blocks[static_cast<size_t>(l)] += weights.reg * from.transpose() * from;
    blocks[static_cast<size_t>(m)].bottomRightCorner<3, 3>() += weights.reg * Eigen::Matrix3d::Identity();
    const size_t b = edge_block(l, m);
    if (l > m)
      blocks[b] += weights.reg * from.transpose() * to;
    else
      blocks[b] += weights.reg * to.transpose() * from;
    gradient.segment<12>(12 * l) += weights.reg * from.transpose() * term.residual;
    gradient.segment<3>(12 * m + 9) -= weights.reg * term.residual;
  }
  for (const Handle& h : handles) {
    const Eigen::Vector3d r = terms::constraint_residual(scaled_row(problem_.nodes.row(h.node), scale_),
                                                         scaled_row(x.translation.row(h.node), scale_), h.target / scale_);
    blocks[static_cast<size_t>(h.node)].bottomRightCorner<3, 3>() += weights.con * Eigen::Matrix3d::Identity();
    gradient.segment<3>(12 * h.node + 9) += weights.con * r;
  }
  double* values = normal_.valuePtr();
  for (size_t b = 0; b < blocks.size(); ++b)
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j) {
        const int offset = block_offsets_[b][static_cast<size_t>(12 * i + j)];
        if (offset >= 0) values[offset] = blocks[b](i, j);
      }
}

void FreeEDSolver::normal_equations(const std::vector<Handle>& handles, const NodeTransforms& x,
                                    const FreeEDWeights& weights, Eigen::SparseMatrix<double>& H, Eigen::VectorXd& b) {
  check_transforms(problem_, x);
  validate_handles(handles, static_cast<int>(problem_.nodes.rows()), "free ED");
  assemble(handles, x, weights, b);
  // Unknowns here are (A_l, t_l / s); in the unscaled t_l of free_ed_jacobian the t rows and
  // columns carry one factor 1 / s each.
  Eigen::VectorXd unscale = Eigen::VectorXd::Ones(normal_.rows());
  for (Eigen::Index l = 0; l < problem_.nodes.rows(); ++l) unscale.segment<3>(12 * l + 9).setConstant(1.0 / scale_);
  const Eigen::SparseMatrix<double> lower = normal_.triangularView<Eigen::Lower>();
  const Eigen::SparseMatrix<double> full = Eigen::SparseMatrix<double>(lower.selfadjointView<Eigen::Lower>());
  H = unscale.asDiagonal() * full * unscale.asDiagonal();
  b = unscale.asDiagonal() * b;
}

double FreeEDSolver::energy(const std::vector<Handle>& handles, const NodeTransforms& x,
                            const FreeEDWeights& weights) const {
  return free_ed_residuals(problem_, handles, x, weights).squaredNorm();
}

NodeTransforms FreeEDSolver::solve(const std::vector<Handle>& handles, const NodeTransforms& start,
                                   const FreeEDOptions& options, FreeEDReport* report) {
  check_transforms(problem_, start);
  validate_handles(handles, static_cast<int>(problem_.nodes.rows()), "free ED");
  FreeEDReport local;
  FreeEDReport& out = report ? *report : local;
  out = FreeEDReport{};
  FreeEDWeights weights = options.weights;
  NodeTransforms x = start;
  double cost = energy(handles, x, weights);
  const Eigen::Index unknowns = normal_.rows();
  Eigen::VectorXd gradient;
  // Levenberg-style damping on top of Gauss-Newton: without handles on every rigid degree of
  // freedom (one handle leaves a rotation about it free) J^T J is singular.
  double damping = -1.0;
  auto residual_met = [&] {
    return handle_residual(handles, transformed_nodes(problem_.nodes, x)).max <= options.handle_tolerance * scale_;
  };
  while (out.iterations < options.max_iterations) {
    assemble(handles, x, weights, gradient);
    double* values = normal_.valuePtr();
    std::vector<double> diagonal(static_cast<size_t>(unknowns));
    for (Eigen::Index l = 0; l < problem_.nodes.rows(); ++l)
      for (int i = 0; i < 12; ++i)
        diagonal[static_cast<size_t>(12 * l + i)] = values[block_offsets_[static_cast<size_t>(l)][static_cast<size_t>(13 * i)]];
    if (damping < 0) {
      double mean = 0;
      for (double d : diagonal) mean += d;
      damping = 1e-6 * std::max(1e-12, mean / static_cast<double>(unknowns));
    }
    bool accepted = false;
    double new_cost = cost;
    for (int attempt = 0; attempt < 12 && !accepted; ++attempt) {
      for (Eigen::Index l = 0; l < problem_.nodes.rows(); ++l)
        for (int i = 0; i < 12; ++i)
          values[block_offsets_[static_cast<size_t>(l)][static_cast<size_t>(13 * i)]] =
              diagonal[static_cast<size_t>(12 * l + i)] + damping;
      cholesky_.factorize(normal_);
      if (cholesky_.info() != Eigen::Success) {
        damping *= 10;
        continue;
      }
      const Eigen::VectorXd step = cholesky_.solve(-gradient);
      NodeTransforms candidate = x;
      for (Eigen::Index l = 0; l < problem_.nodes.rows(); ++l) {
        candidate.linear.row(l) += step.segment<9>(12 * l).transpose();
        candidate.translation.row(l) += scale_ * step.segment<3>(12 * l + 9).transpose();
      }
      new_cost = energy(handles, candidate, weights);
      if (std::isfinite(new_cost) && new_cost <= cost) {
        x = std::move(candidate);
        accepted = true;
        damping = std::max(1e-15, damping / 3);
      } else {
        damping *= 4;
      }
    }
    if (!accepted) break;
    ++out.iterations;
    // Sumner's termination test: the energy changed by less than 1e-6 (1 + E).
    const bool converged = cost - new_cost < 1e-6 * (1 + new_cost);
    cost = new_cost;
    if (!converged) continue;
    if (residual_met() || out.relaxations >= options.max_relaxations) break;
    weights.rot /= 2;
    weights.reg /= 2;
    ++out.relaxations;
    cost = energy(handles, x, weights);
  }
  out.energy = cost;
  out.final_weights = weights;
  return x;
}

Vertices FreeEDSolver::mesh(const NodeTransforms& x) const {
  return apply_node_transforms(problem_.vertices, problem_.nodes, problem_.skinning, x);
}

Vertices FreeEDSolver::deformed_nodes(const NodeTransforms& x) const { return transformed_nodes(problem_.nodes, x); }

}  // namespace demea::edit
