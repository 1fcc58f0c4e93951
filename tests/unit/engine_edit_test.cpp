// The editing solvers on the shipped demo bundle (resources/models/hand-demea-8.demea). The repo
// holds no dataset, so a "held-out sample" is the decoded pose of a random latent within +-2 std
// of the bundle's latent statistics (fixed seeds): a pose the model can represent exactly.
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "demea/edit/editor.hpp"
#include "demea/core/error.hpp"
#include "demea/geometry/metrics.hpp"

namespace {

using namespace demea;
using namespace demea::edit;

const std::string kHand = std::string(DEMEA_RESOURCE_DIR) + "/models/hand-demea-8.demea";

const Model& hand() {
  static const auto model = Model::load(kHand);
  return *model;
}

std::vector<float> sample_latent(const Model& model, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> within(-2.0, 2.0);
  std::vector<float> z = model.latent_stats().mean;
  for (size_t d = 0; d < z.size(); ++d) z[d] += static_cast<float>(within(rng) * model.latent_stats().std[d]);
  return z;
}

double diagonal() { return bounding_box_diagonal(hand().mesh_template().mesh.V); }

TEST(LearnedSolve, HandlesOnAllNodesAtASamplesPositionsRecoverItsMesh) {
  const Model& model = hand();
  const auto mean = model.latent_stats().mean;
  Editor editor(model);
  double worst_factor = 1e300;
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto sample = sample_latent(model, seed);
    const Vertices target_mesh = model.decode(sample), target_nodes = model.deformed_nodes(sample);
    std::vector<Handle> handles;
    for (int l = 0; l < target_nodes.rows(); ++l) handles.push_back({l, false, target_nodes.row(l).transpose()});
    const double before = per_vertex_error(model.decode(mean), target_mesh).mean();
    const SolveResult r = editor.solve(handles, mean, {});
    const double after = per_vertex_error(r.vertices, target_mesh).mean();
    std::cout << "seed " << seed << ": mean vertex error " << before << " -> " << after << " (factor " << before / after
              << "), " << r.iterations << " iterations, " << r.seconds << " s\n";
    worst_factor = std::min(worst_factor, before / after);
  }
  // Measured with the default prior weight 5: factors 315, 237, 221 (at weight 1: 1563, 1175, 1094).
  EXPECT_GT(worst_factor, 100.0);
}

TEST(LearnedSolve, PinnedThirdOfTheNodesStaysWhileOneNodeIsDragged) {
  const Model& model = hand();
  const auto mean = model.latent_stats().mean;
  Editor editor(model);
  const Vertices start_nodes = editor.current_nodes(mean);
  const int L = static_cast<int>(start_nodes.rows());
  double worst = 0;
  for (int dragged : {L / 2 + 1, L - 2, 4}) {
    std::vector<Handle> handles;
    for (int l = 0; l < L; l += 3)
      if (l != dragged) handles.push_back(pin_handle(l));
    hold_pins(handles, start_nodes);
    handles.push_back({dragged, false, start_nodes.row(dragged).transpose() + 0.1 * diagonal() * Eigen::Vector3d(0, 1, 0)});
    const SolveResult r = editor.solve(handles, mean, {});
    double moved = 0;
    for (const Handle& h : handles)
      if (h.pin) moved = std::max(moved, (r.nodes.row(h.node) - start_nodes.row(h.node)).norm());
    const double pulled = (r.nodes.row(dragged) - start_nodes.row(dragged)).norm();
    // With a third of the graph held, a latent of 8 numbers can barely move one node on its own:
    // the hybrid solver meets the drag, with the pins, on top of the same latent.
    SolveOptions hybrid;
    hybrid.kind = SolverKind::Hybrid;
    const SolveResult h = editor.solve(handles, mean, hybrid);
    std::cout << "drag node " << dragged << " by 0.1 of the diagonal: learned: pinned nodes moved at most "
              << moved / diagonal() << " of the diagonal, the dragged node " << pulled / diagonal()
              << "; hybrid: residual max " << h.residual_max / diagonal() << "\n";
    // A pin one graph edge from a node dragged by a tenth of the hand is an extreme stretch; the
    // free-ED relaxation ends within 1e-3 of the diagonal there (measured 0.6e-3 for node 4).
    EXPECT_LE(h.residual_max, 1e-3 * diagonal());
    EXPECT_GT(pulled, 0.0);
    worst = std::max(worst, moved);
  }
  EXPECT_LT(worst, 0.01 * diagonal());
}

TEST(LearnedSolve, ACarriedJacobianEndsADragWhereExactJacobiansDo) {
  // A drag of 30 one-step moves carries (and Broyden-updates) the handle Jacobian; at the end,
  // the carried solve converged further must reach the cost of a solve with a fresh exact
  // Jacobian at every step, while evaluating far fewer exact Jacobians than it took steps.
  const Model& model = hand();
  const auto mean = model.latent_stats().mean;
  Editor editor(model);
  const Vertices start_nodes = editor.current_nodes(mean);
  const int L = static_cast<int>(start_nodes.rows());
  std::vector<Handle> handles;
  for (int l = 0; l < L; l += 6) handles.push_back(pin_handle(l));
  hold_pins(handles, start_nodes);
  const int dragged = L / 2 + 1;
  handles.push_back({dragged, false, start_nodes.row(dragged).transpose()});
  SolveOptions one_step;
  one_step.learned.max_iterations = 1;
  std::vector<float> latent = mean;
  int jacobians = 0, steps = 0;
  for (int move = 1; move <= 30; ++move) {
    handles.back().target = start_nodes.row(dragged).transpose() + 0.002 * move * diagonal() * Eigen::Vector3d(0, 1, 0);
    const SolveResult r = editor.solve(handles, latent, one_step);
    latent = r.latent;
    jacobians += r.jacobians;
    steps += r.iterations;
  }
  const SolveResult carried = editor.solve(handles, latent, {});
  LatentSolveOptions evaluate_only, exact_options;
  evaluate_only.max_iterations = 0;  // the report's cost is the cost at the start latent
  exact_options.max_iterations = 20;
  LatentSolveReport carried_report, exact_report;
  solve_latent(model, handles, carried.latent, evaluate_only, &carried_report);
  solve_latent(model, handles, mean, exact_options, &exact_report);
  std::cout << "30 moves: " << steps << " steps, " << jacobians << " exact Jacobians; final cost carried "
            << carried_report.cost << ", exact from the start " << exact_report.cost << "\n";
  EXPECT_LT(jacobians, steps / 2);
  EXPECT_LE(carried_report.cost, exact_report.cost * (1 + 1e-3));
}

TEST(HybridSolve, MeetsHandlesTheLearnedSolveCannotAndReusesOneAnalysis) {
  const Model& model = hand();
  const auto mean = model.latent_stats().mean;
  Editor editor(model);
  const Vertices start_nodes = editor.current_nodes(mean);
  std::vector<Handle> handles = {pin_handle(0), pin_handle(7)};
  hold_pins(handles, start_nodes);
  handles.push_back({20, false, start_nodes.row(20).transpose() + 0.08 * diagonal() * Eigen::Vector3d(1, 0, 0)});
  SolveOptions learned, hybrid;
  hybrid.kind = SolverKind::Hybrid;
  const SolveResult a = editor.solve(handles, mean, learned);
  const SolveResult b = editor.solve(handles, mean, hybrid);
  std::cout << "residual max: learned " << a.residual_max / diagonal() << " (" << a.iterations << " iterations, "
            << a.seconds << " s), hybrid " << b.residual_max / diagonal() << " of the diagonal (" << b.iterations
            << " iterations, " << b.seconds << " s)\n";
  EXPECT_GT(a.residual_max, 1e-3 * diagonal());
  EXPECT_LE(b.residual_max, 1.01e-4 * diagonal());
  // A second move warm-started from the first reuses the free-ED solver's symbolic analysis.
  handles.back().target += 0.01 * diagonal() * Eigen::Vector3d(0, 0, 1);
  const SolveResult c = editor.solve(handles, b.latent, hybrid, &b.ed);
  std::cout << "next move, warm: " << c.iterations << " iterations, " << c.seconds << " s\n";
  EXPECT_LE(c.residual_max, 1.01e-4 * diagonal());
  ASSERT_NE(editor.free_ed_solver(), nullptr);
  EXPECT_EQ(editor.free_ed_solver()->symbolic_analyses(), 1);
  // Free ED alone starts from the start pose and leaves the latent alone.
  SolveOptions ed;
  ed.kind = SolverKind::FreeED;
  const SolveResult d = editor.solve(handles, mean, ed);
  std::cout << "free ED: " << d.iterations << " iterations, " << d.seconds << " s\n";
  EXPECT_EQ(d.latent, mean);
  EXPECT_LE(d.residual_max, 1.01e-4 * diagonal());
}

TEST(Reencode, FindsTheLatentOfADecodedPose) {
  const Model& model = hand();
  const Editor editor(model);
  const auto sample = sample_latent(model, 11);
  const Vertices mesh = model.decode(sample);
  double error = -1;
  const auto z = editor.reencode(mesh, &error);
  const double mean_error = per_vertex_error(model.decode(model.latent_stats().mean), mesh).mean();
  std::cout << "re-encode: mean vertex error " << error << " (the mean pose: " << mean_error << ")\n";
  EXPECT_LT(error, 0.1 * mean_error);
  EXPECT_THROW(editor.reencode(mesh.topRows(10)), Error);
}

TEST(Editor, RejectsBadHandlesAndFreeEDWithoutAGraph) {
  const Model& model = hand();
  Editor editor(model);
  const auto mean = model.latent_stats().mean;
  EXPECT_THROW(editor.solve({{model.handle_count(), false, Eigen::Vector3d::Zero()}}, mean, {}), Error);
  EXPECT_THROW(editor.solve({}, std::vector<float>(3, 0.0f), {}), Error);
  const auto ca = Model::load(std::string(DEMEA_RESOURCE_DIR) + "/models/hand-ca-8.demea");
  Editor ca_editor(*ca);
  SolveOptions ed;
  ed.kind = SolverKind::FreeED;
  EXPECT_THROW(ca_editor.solve({{0, false, Eigen::Vector3d::Zero()}}, ca->latent_stats().mean, ed), Error);
  // The learned solver on a model without a graph drags mesh vertices.
  const Vertices V = ca->decode(ca->latent_stats().mean);
  const Eigen::Vector3d target = V.row(5).transpose() + Eigen::Vector3d(0.0, 0.01, 0.0);
  const SolveResult r = ca_editor.solve({{5, false, target}}, ca->latent_stats().mean, {});
  EXPECT_LT((r.vertices.row(5).transpose() - target).norm(), (V.row(5).transpose() - target).norm());
}

}  // namespace
