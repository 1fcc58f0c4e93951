// Editing without a network: the shared embedded-deformation formula, handle files, and the free
// ED solver (Sumner et al. 2007): handles met, rigid motions kept rigid, the Gauss-Newton Jacobian
// against finite differences, and one symbolic analysis for any number of moves.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "demea/template/ed_graph.hpp"
#include "demea/edit/free_ed.hpp"
#include "demea/edit/handles.hpp"
#include "demea/edit/node_transforms.hpp"
#include "demea/core/error.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;
using namespace demea::edit;

// A lumpy sphere (642 vertices) with a 60-node graph and the paper's 6-neighbour skinning.
FreeEDProblem sphere_problem() {
  const TriMesh mesh = demea::testing::lumpy_sphere(3);
  const EDGraph graph = build_ed_graph(mesh, 60);
  return {mesh.V, graph.positions, graph.edges, compute_skinning(mesh.V, graph.positions, 6)};
}

Eigen::Matrix3d test_rotation() {
  return (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
}

TEST(NodeTransforms, IdentityReproducesTheMeshAndRigidNodesMoveItRigidly) {
  const FreeEDProblem p = sphere_problem();
  const int L = static_cast<int>(p.nodes.rows());
  EXPECT_LT((apply_node_transforms(p.vertices, p.nodes, p.skinning, NodeTransforms::identity(L)) - p.vertices)
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  // Every node rotated by R about the origin and shifted by s: A_l = R, t_l = R g_l + s - g_l.
  const Eigen::Matrix3d R = test_rotation();
  const Eigen::RowVector3d s(0.3, -0.2, 0.5);
  NodeTransforms rigid = NodeTransforms::identity(L);
  for (int l = 0; l < L; ++l) {
    rigid.set_matrix(l, R);
    rigid.translation.row(l) = p.nodes.row(l) * R.transpose() + s - p.nodes.row(l);
  }
  const Vertices expected = (p.vertices * R.transpose()).rowwise() + s;
  EXPECT_LT((apply_node_transforms(p.vertices, p.nodes, p.skinning, rigid) - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_THROW(apply_node_transforms(p.vertices, p.nodes.topRows(10), p.skinning, rigid), Error);
}

TEST(Handles, JsonRoundTripAndOneClearErrorPerBadEntry) {
  const auto j = nlohmann::json::parse(R"([{"node": 3, "target": [0.1, 0.2, 0.3]}, {"node": 7, "pin": true}])");
  const auto handles = handles_from_json(j, "h.json");
  ASSERT_EQ(handles.size(), 2u);
  EXPECT_EQ(handles[0].node, 3);
  EXPECT_FALSE(handles[0].pin);
  EXPECT_DOUBLE_EQ(handles[0].target.y(), 0.2);
  EXPECT_TRUE(handles[1].pin);
  EXPECT_EQ(handles_to_json(handles), j);

  for (const char* bad : {R"({"node": 1})", R"([{"target": [1, 2, 3]}])", R"([{"node": 1, "target": [1, 2]}])",
                          R"([{"node": 1}])", R"([{"node": 1, "pin": true, "target": [1, 2, 3]}])",
                          R"([{"node": 1.5, "pin": true}])", R"([{"node": 1, "pin": "yes"}])"}) {
    try {
      handles_from_json(nlohmann::json::parse(bad), "h.json");
      FAIL() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("h.json: ", 0), 0u) << e.what();
    }
  }
  std::vector<Handle> twice = {{2, false, Eigen::Vector3d::Zero()}, {2, true, Eigen::Vector3d::Zero()}};
  EXPECT_THROW(validate_handles(twice, 10, "h.json"), Error);
  EXPECT_THROW(validate_handles({{10, false, Eigen::Vector3d::Zero()}}, 10, "h.json"), Error);
  EXPECT_THROW(load_handles("/nonexistent/handles.json"), Error);
  EXPECT_EQ(parse_solver_kind("hybrid"), SolverKind::Hybrid);
  EXPECT_STREQ(solver_kind_name(parse_solver_kind("ed")), "ed");
  EXPECT_THROW(parse_solver_kind("fast"), Error);
}

TEST(FreeED, JacobianMatchesFiniteDifferencesAndTheSolversNormalEquations) {
  const FreeEDProblem p = sphere_problem();
  const int L = static_cast<int>(p.nodes.rows());
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  NodeTransforms x = NodeTransforms::identity(L);
  for (int l = 0; l < L; ++l)
    for (int i = 0; i < 9; ++i) x.linear(l, i) += noise(rng);
  for (int l = 0; l < L; ++l)
    for (int i = 0; i < 3; ++i) x.translation(l, i) = noise(rng);
  const std::vector<Handle> handles = {{4, false, Eigen::Vector3d(0.5, 0.1, -0.2)}, {17, true, p.nodes.row(17).transpose()}};
  const FreeEDWeights w;
  const Eigen::SparseMatrix<double> J = free_ed_jacobian(p, handles, x, w);
  const Eigen::VectorXd f = free_ed_residuals(p, handles, x, w);
  ASSERT_EQ(J.rows(), f.size());
  ASSERT_EQ(J.cols(), 12 * L);
  const Eigen::MatrixXd dense = J;
  const double h = 1e-6;
  double worst = 0;
  for (int l = 0; l < L; l += 7)
    for (int i = 0; i < 12; ++i) {
      NodeTransforms plus = x, minus = x;
      double& a = i < 9 ? plus.linear(l, i) : plus.translation(l, i - 9);
      double& b = i < 9 ? minus.linear(l, i) : minus.translation(l, i - 9);
      a += h;
      b -= h;
      const Eigen::VectorXd numeric = (free_ed_residuals(p, handles, plus, w) - free_ed_residuals(p, handles, minus, w)) / (2 * h);
      worst = std::max(worst, (numeric - dense.col(12 * l + i)).cwiseAbs().maxCoeff());
    }
  EXPECT_LT(worst, 1e-6);

  FreeEDSolver solver(p);
  Eigen::SparseMatrix<double> H;
  Eigen::VectorXd b;
  solver.normal_equations(handles, x, w, H, b);
  const Eigen::MatrixXd expected_H = dense.transpose() * dense;
  EXPECT_LT((Eigen::MatrixXd(H) - expected_H).cwiseAbs().maxCoeff(), 1e-9 * expected_H.cwiseAbs().maxCoeff());
  EXPECT_LT((b - dense.transpose() * f).cwiseAbs().maxCoeff(), 1e-9 * (dense.transpose() * f).cwiseAbs().maxCoeff());

  // The solver's step (Schur complement on the translations) is the dense damped Gauss-Newton step.
  const double damping = 1e-3, s = bounding_box_diagonal(p.vertices);
  Eigen::VectorXd metric = Eigen::VectorXd::Ones(12 * L);
  for (int l = 0; l < L; ++l) metric.segment<3>(12 * l + 9).setConstant(1.0 / (s * s));
  const Eigen::MatrixXd damped = expected_H + Eigen::MatrixXd(damping * metric.asDiagonal());
  const Eigen::VectorXd expected_step = damped.ldlt().solve(-(dense.transpose() * f));
  const Eigen::VectorXd step = solver.gauss_newton_step(handles, x, w, damping);
  EXPECT_LT((step - expected_step).cwiseAbs().maxCoeff(), 1e-8 * expected_step.cwiseAbs().maxCoeff());
}

TEST(FreeED, HandlesAreMetToOneTenThousandthOfTheDiagonal) {
  const FreeEDProblem p = sphere_problem();
  const double diagonal = bounding_box_diagonal(p.vertices);
  const Eigen::Vector3d pull = 0.1 * diagonal * Eigen::Vector3d(1, 1, 0).normalized();
  std::vector<Handle> handles = {{3, false, p.nodes.row(3).transpose() + pull},
                                 {20, false, p.nodes.row(20).transpose() - 0.5 * pull},
                                 pin_handle(41),
                                 pin_handle(55)};
  hold_pins(handles, p.nodes);
  FreeEDSolver solver(p);
  FreeEDReport report;
  const NodeTransforms x = solver.solve(handles, NodeTransforms::identity(static_cast<int>(p.nodes.rows())), {}, &report);
  const HandleResidual met = handle_residual(handles, solver.deformed_nodes(x));
  EXPECT_LE(met.max, 1e-4 * diagonal) << report.iterations << " iterations, " << report.relaxations << " relaxations";
  // Sumner's weights alone leave the handles short (E_con is soft): the relaxation is what meets them.
  FreeEDOptions plain;
  plain.max_relaxations = 0;
  const NodeTransforms y = solver.solve(handles, NodeTransforms::identity(static_cast<int>(p.nodes.rows())), plain);
  EXPECT_GT(handle_residual(handles, solver.deformed_nodes(y)).max, 1e-4 * diagonal);
  EXPECT_EQ(solver.symbolic_analyses(), 1);
}

TEST(FreeED, RigidMotionOfAllHandlesMovesTheMeshRigidly) {
  const FreeEDProblem p = sphere_problem();
  const Eigen::Matrix3d R = test_rotation();
  const Eigen::RowVector3d s(0.4, 0.1, -0.3);
  std::vector<Handle> handles;
  for (int l = 0; l < p.nodes.rows(); ++l) handles.push_back({l, false, (p.nodes.row(l) * R.transpose() + s).transpose()});
  FreeEDSolver solver(p);
  const NodeTransforms x = solver.solve(handles, NodeTransforms::identity(static_cast<int>(p.nodes.rows())));
  const Vertices expected = (p.vertices * R.transpose()).rowwise() + s;
  EXPECT_LT((solver.mesh(x) - expected).rowwise().norm().maxCoeff(), 1e-6 * bounding_box_diagonal(p.vertices));
}

TEST(FreeED, OneSymbolicAnalysisServesEveryMoveAndBadHandlesThrow) {
  const FreeEDProblem p = sphere_problem();
  FreeEDSolver solver(p);
  const int L = static_cast<int>(p.nodes.rows());
  NodeTransforms x = NodeTransforms::identity(L);
  for (int move = 0; move < 4; ++move) {
    std::vector<Handle> handles = {{5, false, p.nodes.row(5).transpose() + Eigen::Vector3d(0.02 * move, 0, 0)}};
    if (move >= 2) handles.push_back({30 + move, true, p.nodes.row(30 + move).transpose()});
    x = solver.solve(handles, x);
  }
  EXPECT_EQ(solver.symbolic_analyses(), 1);
  EXPECT_THROW(solver.solve({{L, false, Eigen::Vector3d::Zero()}}, x), Error);
  EXPECT_THROW(solver.solve({{0, false, Eigen::Vector3d(NAN, 0, 0)}}, x), Error);
  EXPECT_THROW(solver.solve({}, NodeTransforms::identity(L - 1)), Error);
}

}  // namespace
