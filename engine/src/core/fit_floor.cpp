#include "demea/core/fit_floor.hpp"

#include <Eigen/LU>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/geometry/metrics.hpp"
#include "edit/sparse_cholesky.hpp"

namespace demea {
namespace {

using edit::NodeTransforms;

// Weight on every node so that a node no vertex depends on keeps its start translation.
constexpr double kTranslationAnchor = 1e-9;

// The rotation R minimising sum w |R a - b|^2 given H = sum w a b^T (Kabsch, no reflection).
Eigen::Matrix3d best_rotation(const Eigen::Matrix3d& H) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d& U = svd.matrixU();
  const Eigen::Matrix3d& V = svd.matrixV();
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (V * U.transpose()).determinant() < 0 ? -1.0 : 1.0;
  return V * D * U.transpose();
}

double rotation_angle_deg(const Eigen::Matrix3d& R) {
  return std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0)) * 180.0 / M_PI;
}

// Per node: the (vertex, weight) pairs of the vertices it moves.
struct NodeNeighbourhoods {
  std::vector<std::vector<std::pair<int, double>>> of_node;

  explicit NodeNeighbourhoods(const Skinning& s, int nodes) : of_node(static_cast<size_t>(nodes)) {
    for (Eigen::Index v = 0; v < s.nodes.rows(); ++v)
      for (int j = 0; j < s.k(); ++j)
        if (s.weights(v, j) > 0) of_node[static_cast<size_t>(s.nodes(v, j))].emplace_back(static_cast<int>(v), s.weights(v, j));
  }
};

// W^T W + anchor I, with W the vertices x nodes skinning matrix.
Eigen::SparseMatrix<double> normal_matrix(const Skinning& s, int nodes) {
  std::vector<Eigen::Triplet<double>> entries;
  for (Eigen::Index v = 0; v < s.nodes.rows(); ++v)
    for (int a = 0; a < s.k(); ++a)
      for (int b = 0; b < s.k(); ++b) entries.emplace_back(s.nodes(v, a), s.nodes(v, b), s.weights(v, a) * s.weights(v, b));
  for (int l = 0; l < nodes; ++l) entries.emplace_back(l, l, kTranslationAnchor);
  Eigen::SparseMatrix<double> M(nodes, nodes);
  M.setFromTriplets(entries.begin(), entries.end());
  return M;
}

}  // namespace

namespace {

double squared_error(const Vertices& a, const Vertices& b) { return (a - b).squaredNorm(); }

// The translations that fit `target` best for the current rotations: the mesh is linear in them,
// W t = target - (the mesh with t = 0).
void solve_translations(const MeshTemplate& t, const Vertices& target,
                        const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>& normal, NodeTransforms& x) {
  const Skinning& s = t.skinning;
  NodeTransforms rotations_only = x;
  rotations_only.translation.setZero();
  const Vertices rest = target - edit::apply_node_transforms(t.mesh.V, t.graph.positions, s, rotations_only);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(x.num_nodes(), 3);
  for (Eigen::Index v = 0; v < rest.rows(); ++v)
    for (int j = 0; j < s.k(); ++j) rhs.row(s.nodes(v, j)) += s.weights(v, j) * rest.row(v);
  rhs += kTranslationAnchor * x.translation;
  x.translation = normal.solve(rhs);
}

// One Levenberg-Marquardt step over every node's (rotation increment, translation) at once:
// vertex v moves by sum_j w_j (-[R_j a_j]x d_j + dt_j) for increments d (rotations, R <- exp(d) R).
// `solver` carries the symbolic analysis between steps: the pattern of J^T J never changes.
NodeTransforms levenberg_marquardt_step(const MeshTemplate& t, const Vertices& target, const Vertices& current,
                                        const NodeTransforms& x, double damping, edit::SparseCholesky& solver,
                                        bool& analysed) {
  const Vertices& P = t.mesh.V;
  const Vertices& g = t.graph.positions;
  const Skinning& s = t.skinning;
  const int nodes = x.num_nodes();
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<size_t>(P.rows()) * static_cast<size_t>(s.k()) * 12);
  for (Eigen::Index v = 0; v < P.rows(); ++v)
    for (int j = 0; j < s.k(); ++j) {
      const double w = s.weights(v, j);
      if (w <= 0) continue;
      const int l = s.nodes(v, j);
      const Eigen::Vector3d q = x.matrix(l) * (P.row(v) - g.row(l)).transpose();
      const Eigen::Matrix3d cross_q = (Eigen::Matrix3d() << 0, -q.z(), q.y(), q.z(), 0, -q.x(), -q.y(), q.x(), 0).finished();
      for (int r = 0; r < 3; ++r) {
        const auto row = static_cast<int>(3 * v + r);
        for (int c = 0; c < 3; ++c)
          if (cross_q(r, c) != 0) entries.emplace_back(row, 6 * l + c, -w * cross_q(r, c));
        entries.emplace_back(row, 6 * l + 3 + r, w);
      }
    }
  Eigen::SparseMatrix<double> J(static_cast<Eigen::Index>(3 * P.rows()), 6 * nodes);
  J.setFromTriplets(entries.begin(), entries.end());
  Eigen::SparseMatrix<double> A = J.transpose() * J;
  for (int i = 0; i < 6 * nodes; ++i) A.coeffRef(i, i) += damping * (1.0 + A.coeff(i, i));
  const Eigen::SparseMatrix<double> lower = A.triangularView<Eigen::Lower>();
  const Vertices difference = current - target;  // row-major: x, y, z of vertex 0, then vertex 1, ...
  const Eigen::VectorXd residual = Eigen::Map<const Eigen::VectorXd>(difference.data(), difference.size());
  if (!analysed) solver.analyze(lower);
  analysed = true;
  NodeTransforms next = x;
  if (!solver.factorize(lower)) return next;
  const Eigen::VectorXd step = solver.solve(-(J.transpose() * residual));
  if (!step.allFinite()) return next;
  for (int l = 0; l < nodes; ++l) {
    const Eigen::Vector3d d = step.segment<3>(6 * l);
    const double angle = d.norm();
    if (angle > 0) next.set_matrix(l, Eigen::AngleAxisd(angle, d / angle).toRotationMatrix() * x.matrix(l));
    next.translation.row(l) += step.segment<3>(6 * l + 3).transpose();
  }
  return next;
}

}  // namespace

NodeTransforms best_node_transforms(const MeshTemplate& t, const Vertices& target, int iterations) {
  const Vertices& P = t.mesh.V;
  const Vertices& g = t.graph.positions;
  const Skinning& s = t.skinning;
  const int nodes = t.graph.num_nodes();
  if (target.rows() != P.rows())
    throw Error("fit floor: a target mesh has " + std::to_string(target.rows()) + " vertices, the template " +
                std::to_string(P.rows()));
  const NodeNeighbourhoods around(s, nodes);
  NodeTransforms x = NodeTransforms::identity(nodes);
  for (int l = 0; l < nodes; ++l) {
    const int vertex = t.graph.node_vertex[l];
    x.translation.row(l) = target.row(vertex) - g.row(l);
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    for (const auto& [v, w] : around.of_node[static_cast<size_t>(l)])
      H += w * (P.row(v) - g.row(l)).transpose() * (target.row(v) - target.row(vertex));
    x.set_matrix(l, best_rotation(H));
  }
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> normal(normal_matrix(s, nodes));
  if (normal.info() != Eigen::Success) throw Error("fit floor: the skinning's normal equations cannot be factorised");
  solve_translations(t, target, normal, x);

  Vertices current = edit::apply_node_transforms(P, g, s, x);
  double error = squared_error(current, target), damping = 1e-4;
  edit::SparseCholesky solver;
  bool analysed = false;
  for (int iteration = 0; iteration < iterations && error > 0; ++iteration) {
    const NodeTransforms next = levenberg_marquardt_step(t, target, current, x, damping, solver, analysed);
    const Vertices moved = edit::apply_node_transforms(P, g, s, next);
    const double next_error = squared_error(moved, target);
    if (next_error < error) {
      const bool converged = error - next_error < 1e-9 * error;
      x = next, current = moved, error = next_error, damping = std::max(1e-9, damping / 10);
      if (converged) break;
    } else {
      damping *= 10;
      if (damping > 1e3) break;
    }
  }
  return x;
}

FitFloor fit_floor(const MeshTemplate& t, const std::vector<Vertices>& targets, const FitFloorOptions& options) {
  FitFloor floor;
  if (targets.empty()) return floor;
  ArtifactPool artifacts(t.mesh.F);
  std::vector<double> errors, node_angles, global_angles;
  const Eigen::RowVector3d template_centre = t.mesh.V.colwise().mean();
  const Vertices centred_template = t.mesh.V.rowwise() - template_centre;
  for (const Vertices& target : targets) {
    const NodeTransforms x = best_node_transforms(t, target, options.iterations);
    const Vertices fitted = edit::apply_node_transforms(t.mesh.V, t.graph.positions, t.skinning, x);
    const Eigen::VectorXd e = per_vertex_error(fitted, target);
    errors.insert(errors.end(), e.data(), e.data() + e.size());
    artifacts.add(fitted, target);
    for (int l = 0; l < x.num_nodes(); ++l) node_angles.push_back(rotation_angle_deg(x.matrix(l)));
    const Vertices centred = target.rowwise() - target.colwise().mean();
    global_angles.push_back(rotation_angle_deg(best_rotation(centred_template.transpose() * centred)));
  }
  floor.samples = static_cast<int>(targets.size());
  floor.mean_error = summarize(errors).mean;
  const ArtifactStats stats = artifacts.pooled();
  floor.edge_change_p99 = stats.edge_change_p99;
  floor.normal_deviation_p95_deg = stats.normal_deviation_p95_deg;
  floor.median_node_rotation_deg = quantile(node_angles, 0.5);
  floor.median_global_rotation_deg = quantile(global_angles, 0.5);
  return floor;
}

FitFloor fit_floor_on_dataset(const MeshTemplate& t, const std::string& data_dir, const FitFloorOptions& options) {
  const Dataset data = Dataset::open(data_dir);
  const std::vector<int64_t> training = data.training_indices();
  if (training.empty()) throw Error(data_dir, "has no training meshes to measure the fit floor on");
  if (data.train().vertices() != t.mesh.num_vertices())
    throw Error(data_dir, "has meshes of " + std::to_string(data.train().vertices()) + " vertices, the template " +
                              std::to_string(t.mesh.num_vertices()));
  const auto count = std::min<int64_t>(std::max(1, options.samples), static_cast<int64_t>(training.size()));
  std::vector<Vertices> targets;
  for (int64_t i = 0; i < count; ++i)
    targets.push_back(data.train().sample_vertices(training[static_cast<size_t>(i * static_cast<int64_t>(training.size()) / count)]));
  return fit_floor(t, targets, options);
}

nlohmann::json to_json(const FitFloor& floor) {
  return {{"samples", floor.samples},
          {"mean_error", floor.mean_error},
          {"edge_change_p99", floor.edge_change_p99},
          {"normal_deviation_p95_deg", floor.normal_deviation_p95_deg},
          {"median_node_rotation_deg", floor.median_node_rotation_deg},
          {"median_global_rotation_deg", floor.median_global_rotation_deg}};
}

}  // namespace demea
