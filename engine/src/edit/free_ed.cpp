#include "demea/edit/free_ed.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>

#include "demea/core/error.hpp"
#include "edit/free_ed_terms.hpp"
#include "edit/sparse_cholesky.hpp"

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

FreeEDSolver::FreeEDSolver(FreeEDProblem problem)
    : problem_(std::move(problem)), cholesky_(std::make_unique<SparseCholesky>()) {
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

FreeEDSolver::~FreeEDSolver() = default;
FreeEDSolver::FreeEDSolver(FreeEDSolver&&) noexcept = default;
FreeEDSolver& FreeEDSolver::operator=(FreeEDSolver&&) noexcept = default;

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
  blocks_.assign(block_nodes_.size(), Matrix12::Zero());

  rings_.assign(static_cast<size_t>(nodes), {});
  for (int l = 0; l < nodes; ++l) rings_[static_cast<size_t>(l)].push_back(l);
  for (size_t b = static_cast<size_t>(nodes); b < block_nodes_.size(); ++b) {
    rings_[static_cast<size_t>(block_nodes_[b].first)].push_back(block_nodes_[b].second);
    rings_[static_cast<size_t>(block_nodes_[b].second)].push_back(block_nodes_[b].first);
  }
  for (auto& ring : rings_) std::sort(ring.begin(), ring.end());

  // Schur blocks: every pair of nodes in some closed 1-ring (the graph's 2-ring).
  schur_blocks_.clear();
  for (const auto& ring : rings_)
    for (size_t a = 0; a < ring.size(); ++a)
      for (size_t b = 0; b <= a; ++b) schur_blocks_.emplace_back(ring[a], ring[b]);
  std::sort(schur_blocks_.begin(), schur_blocks_.end());
  schur_blocks_.erase(std::unique(schur_blocks_.begin(), schur_blocks_.end()), schur_blocks_.end());
  auto schur_block = [&](int a, int b) {
    const auto key = std::make_pair(std::max(a, b), std::min(a, b));
    return static_cast<int>(std::lower_bound(schur_blocks_.begin(), schur_blocks_.end(), key) - schur_blocks_.begin());
  };
  ring_blocks_.assign(static_cast<size_t>(nodes), {});
  for (int k = 0; k < nodes; ++k) {
    const auto& ring = rings_[static_cast<size_t>(k)];
    for (size_t a = 0; a < ring.size(); ++a)
      for (size_t b = 0; b <= a; ++b) ring_blocks_[static_cast<size_t>(k)].push_back(schur_block(ring[a], ring[b]));
  }

  std::vector<Eigen::Triplet<double>> pattern;
  for (const auto& [r, c] : schur_blocks_)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (r != c || i >= j) pattern.emplace_back(3 * r + i, 3 * c + j, 1.0);
  schur_.resize(3 * nodes, 3 * nodes);
  schur_.setFromTriplets(pattern.begin(), pattern.end());
  schur_.makeCompressed();
  auto value_index = [&](int row, int col) {
    const int* begin = schur_.innerIndexPtr() + schur_.outerIndexPtr()[col];
    const int* end = schur_.innerIndexPtr() + schur_.outerIndexPtr()[col + 1];
    return static_cast<int>(std::lower_bound(begin, end, row) - schur_.innerIndexPtr());
  };
  schur_offsets_.assign(schur_blocks_.size(), {});
  for (size_t b = 0; b < schur_blocks_.size(); ++b) {
    const auto [r, c] = schur_blocks_[b];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        schur_offsets_[b][static_cast<size_t>(3 * i + j)] = (r != c || i >= j) ? value_index(3 * r + i, 3 * c + j) : -1;
  }
  cholesky_->analyze(schur_);
  ++analyses_;
}

size_t FreeEDSolver::edge_block(int a, int b) const {
  const auto nodes = static_cast<std::ptrdiff_t>(problem_.nodes.rows());
  const auto key = std::make_pair(std::max(a, b), std::min(a, b));
  return static_cast<size_t>(std::lower_bound(block_nodes_.begin() + nodes, block_nodes_.end(), key) -
                             block_nodes_.begin());
}

// Fills blocks_ with J^T J at x (node blocks full, edge block (r, c) = rows of node r, columns of
// node c) and gradient with J^T f, in normalised lengths (unknowns: A_l and t_l / s).
void FreeEDSolver::assemble(const std::vector<Handle>& handles, const NodeTransforms& x, const FreeEDWeights& weights,
                            Eigen::VectorXd& gradient) {
  const int nodes = static_cast<int>(problem_.nodes.rows());
  for (auto& block : blocks_) block.setZero();
  gradient.setZero(12 * nodes);
  for (int l = 0; l < nodes; ++l) {
    const auto term = terms::rotation_term(x.linear.row(l).data());
    blocks_[static_cast<size_t>(l)].topLeftCorner<9, 9>() += weights.rot * term.jacobian.transpose() * term.jacobian;
    gradient.segment<9>(12 * l) += weights.rot * term.jacobian.transpose() * term.residual;
  }
  Eigen::Matrix<double, 3, 12> to;  // d residual / d (A_m, t_m) = (0, -I)
  to.setZero();
  to.rightCols<3>() = -Eigen::Matrix3d::Identity();
  for (const auto& [l, m] : directed_edges_) {
    const auto term = terms::regularisation_term(x.linear.row(l).data(), scaled_row(problem_.nodes.row(l), scale_),
                                                 scaled_row(x.translation.row(l), scale_),
                                                 scaled_row(problem_.nodes.row(m), scale_),
                                                 scaled_row(x.translation.row(m), scale_));
    const auto& from = term.jacobian_from;
    blocks_[static_cast<size_t>(l)] += weights.reg * from.transpose() * from;
    blocks_[static_cast<size_t>(m)].bottomRightCorner<3, 3>() += weights.reg * Eigen::Matrix3d::Identity();
    Matrix12& shared = blocks_[edge_block(l, m)];
    if (l > m)
      shared += weights.reg * from.transpose() * to;
    else
      shared += weights.reg * to.transpose() * from;
    gradient.segment<12>(12 * l) += weights.reg * from.transpose() * term.residual;
    gradient.segment<3>(12 * m + 9) -= weights.reg * term.residual;
  }
  for (const Handle& h : handles) {
    const Eigen::Vector3d r = terms::constraint_residual(scaled_row(problem_.nodes.row(h.node), scale_),
                                                         scaled_row(x.translation.row(h.node), scale_), h.target / scale_);
    blocks_[static_cast<size_t>(h.node)].bottomRightCorner<3, 3>() += weights.con * Eigen::Matrix3d::Identity();
    gradient.segment<3>(12 * h.node + 9) += weights.con * r;
  }
}

bool FreeEDSolver::damped_step(const Eigen::VectorXd& gradient, double damping, Eigen::VectorXd& step) {
  using Matrix9 = Eigen::Matrix<double, 9, 9>;
  using Matrix9x3 = Eigen::Matrix<double, 9, 3>;
  const int nodes = static_cast<int>(problem_.nodes.rows());
  // H_{A_k, t_j} for j in k's closed 1-ring.
  auto coupling = [&](int k, int j) -> Matrix9x3 {
    if (j == k) return blocks_[static_cast<size_t>(k)].block<9, 3>(0, 9);
    const Matrix12& b = blocks_[edge_block(k, j)];
    return k > j ? Matrix9x3(b.block<9, 3>(0, 9)) : Matrix9x3(b.block<3, 9>(9, 0).transpose());
  };
  double* values = schur_.valuePtr();
  std::fill(values, values + schur_.nonZeros(), 0.0);
  auto add_block = [&](int block, const Eigen::Matrix3d& m) {
    const auto& offsets = schur_offsets_[static_cast<size_t>(block)];
    for (int e = 0; e < 9; ++e)
      if (offsets[static_cast<size_t>(e)] >= 0) values[offsets[static_cast<size_t>(e)]] += m(e / 3, e % 3);
  };
  Eigen::VectorXd reduced(3 * nodes);
  // Per node the inverse of its damped A-A block, and (A_k^-1 H_{A_k, t_j}) for its ring: kept
  // between steps so no step allocates; the products are fixed-size and coefficient-based (Eigen's
  // blocked GEMM path costs more than it saves at 9 x 9).
  inverse_a_.resize(static_cast<size_t>(nodes));
  couplings_.resize(static_cast<size_t>(nodes));
  solved_couplings_.resize(static_cast<size_t>(nodes));
  for (int k = 0; k < nodes; ++k) {
    const Matrix12& own = blocks_[static_cast<size_t>(k)];
    reduced.segment<3>(3 * k) = gradient.segment<3>(12 * k + 9);
    Matrix9 a = own.topLeftCorner<9, 9>();
    a.diagonal().array() += damping;
    const Eigen::LLT<Matrix9> llt(a);
    if (llt.info() != Eigen::Success) return false;
    inverse_a_[static_cast<size_t>(k)] = llt.solve(Matrix9::Identity());
  }
  for (int k = 0; k < nodes; ++k) {
    const auto& ring = rings_[static_cast<size_t>(k)];
    const Matrix9& inverse = inverse_a_[static_cast<size_t>(k)];
    auto& c = couplings_[static_cast<size_t>(k)];
    auto& w = solved_couplings_[static_cast<size_t>(k)];
    c.resize(ring.size());
    w.resize(ring.size());
    for (size_t a = 0; a < ring.size(); ++a) {
      c[a] = coupling(k, ring[a]);
      w[a].noalias() = inverse.lazyProduct(c[a]);
    }
    const Eigen::Matrix<double, 9, 1> solved_gradient = inverse * gradient.segment<9>(12 * k);
    size_t pair = 0;
    for (size_t a = 0; a < ring.size(); ++a) {
      reduced.segment<3>(3 * ring[a]).noalias() -= c[a].transpose() * solved_gradient;
      for (size_t b = 0; b <= a; ++b, ++pair) {
        // ring is sorted, so ring[a] >= ring[b]: the block's rows belong to ring[a].
        add_block(ring_blocks_[static_cast<size_t>(k)][pair], -(c[a].transpose().lazyProduct(w[b])));
      }
    }
  }
  // H_tt: node blocks on the diagonal (plus damping), edge blocks below it.
  for (int k = 0; k < nodes; ++k) {
    Eigen::Matrix3d d = blocks_[static_cast<size_t>(k)].bottomRightCorner<3, 3>();
    d.diagonal().array() += damping;
    const auto key = std::make_pair(k, k);
    add_block(static_cast<int>(std::lower_bound(schur_blocks_.begin(), schur_blocks_.end(), key) - schur_blocks_.begin()), d);
  }
  for (size_t b = static_cast<size_t>(nodes); b < block_nodes_.size(); ++b) {
    const auto key = block_nodes_[b];
    add_block(static_cast<int>(std::lower_bound(schur_blocks_.begin(), schur_blocks_.end(), key) - schur_blocks_.begin()),
              blocks_[b].block<3, 3>(9, 9));
  }
  if (!cholesky_->factorize(schur_)) return false;
  const Eigen::VectorXd dt = cholesky_->solve(-reduced);
  if (!dt.allFinite()) return false;
  step.resize(12 * nodes);
  for (int k = 0; k < nodes; ++k) {
    Eigen::Matrix<double, 9, 1> rhs = -gradient.segment<9>(12 * k);
    const auto& ring = rings_[static_cast<size_t>(k)];
    for (size_t a = 0; a < ring.size(); ++a) rhs.noalias() -= couplings_[static_cast<size_t>(k)][a] * dt.segment<3>(3 * ring[a]);
    step.segment<9>(12 * k).noalias() = inverse_a_[static_cast<size_t>(k)] * rhs;
    step.segment<3>(12 * k + 9) = dt.segment<3>(3 * k);
  }
  return true;
}

void FreeEDSolver::normal_equations(const std::vector<Handle>& handles, const NodeTransforms& x,
                                    const FreeEDWeights& weights, Eigen::SparseMatrix<double>& H, Eigen::VectorXd& b) {
  check_transforms(problem_, x);
  validate_handles(handles, static_cast<int>(problem_.nodes.rows()), "free ED");
  assemble(handles, x, weights, b);
  // Unknowns here are (A_l, t_l / s); in the unscaled t_l of free_ed_jacobian the t rows and
  // columns carry one factor 1 / s each.
  auto unscale = [&](int i) { return i >= 9 ? 1.0 / scale_ : 1.0; };
  std::vector<Eigen::Triplet<double>> entries;
  for (size_t k = 0; k < blocks_.size(); ++k) {
    const auto [r, c] = block_nodes_[k];
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j) {
        const double v = blocks_[k](i, j) * unscale(i) * unscale(j);
        if (v == 0) continue;
        entries.emplace_back(12 * r + i, 12 * c + j, v);
        if (r != c) entries.emplace_back(12 * c + j, 12 * r + i, v);
      }
  }
  H.resize(b.size(), b.size());
  H.setFromTriplets(entries.begin(), entries.end());
  for (Eigen::Index l = 0; l < problem_.nodes.rows(); ++l) b.segment<3>(12 * l + 9) /= scale_;
}

Eigen::VectorXd FreeEDSolver::gauss_newton_step(const std::vector<Handle>& handles, const NodeTransforms& x,
                                                const FreeEDWeights& weights, double damping) {
  check_transforms(problem_, x);
  validate_handles(handles, static_cast<int>(problem_.nodes.rows()), "free ED");
  Eigen::VectorXd gradient, step;
  assemble(handles, x, weights, gradient);
  if (!damped_step(gradient, damping, step)) throw Error("free ED: the damped Gauss-Newton system is not positive definite");
  for (Eigen::Index l = 0; l < problem_.nodes.rows(); ++l) step.segment<3>(12 * l + 9) *= scale_;
  return step;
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
  Eigen::VectorXd gradient, step;
  // Levenberg-style damping on top of Gauss-Newton: without handles on every rigid degree of
  // freedom (one handle leaves a rotation about it free) J^T J is singular.
  double damping = -1.0;
  auto residual_met = [&] {
    return handle_residual(handles, transformed_nodes(problem_.nodes, x)).max <= options.handle_tolerance * scale_;
  };
  while (out.iterations < options.max_iterations) {
    assemble(handles, x, weights, gradient);
    if (damping < 0) {
      double trace = 0;
      for (size_t l = 0; l < static_cast<size_t>(problem_.nodes.rows()); ++l) trace += blocks_[l].trace();
      damping = 1e-6 * std::max(1e-12, trace / static_cast<double>(gradient.size()));
    }
    bool accepted = false;
    double new_cost = cost;
    for (int attempt = 0; attempt < 12 && !accepted; ++attempt) {
      if (!damped_step(gradient, damping, step)) {
        damping *= 10;
        continue;
      }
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
    // Sumner's termination test: the energy changed by less than 1e-6 (1 + E). While the handles
    // are not met, the weights relax as soon as the energy falls by less than 1e-3 of itself (Li
    // et al.'s test): converging fully at weights about to be halved would be wasted steps.
    const double decrease = cost - new_cost;
    cost = new_cost;
    const bool met = residual_met();
    if (met && decrease < 1e-6 * (1 + new_cost)) break;
    if (met || decrease >= 1e-3 * new_cost) continue;
    if (out.relaxations >= options.max_relaxations) {
      if (decrease < 1e-6 * (1 + new_cost)) break;
      continue;
    }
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
