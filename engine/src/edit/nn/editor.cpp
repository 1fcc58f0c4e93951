#include "demea/edit/editor.hpp"

#include <chrono>

#include "demea/core/error.hpp"
#include "demea/geometry/metrics.hpp"

namespace demea::edit {

Editor::Editor(const Model& model) : model_(model) {}
Editor::~Editor() = default;

Vertices Editor::current_nodes(const std::vector<float>& latent) const {
  return model_.has_ed_graph() ? model_.deformed_nodes(latent) : model_.decode(latent);
}

FreeEDSolver& Editor::free_ed_for(const Vertices& vertices, const Vertices& nodes) {
  if (!free_ed_) {
    const MeshTemplate& t = model_.mesh_template();
    free_ed_ = std::make_unique<FreeEDSolver>(FreeEDProblem{vertices, nodes, t.graph.edges, t.skinning});
  } else {
    free_ed_->set_base(vertices, nodes);
  }
  return *free_ed_;
}

SolveResult Editor::solve(const std::vector<Handle>& handles, const std::vector<float>& start,
                          const SolveOptions& options, const NodeTransforms* ed_start) {
  const auto begin = std::chrono::steady_clock::now();
  if (options.kind != SolverKind::Learned && !model_.has_ed_graph())
    throw Error("the " + std::string(solver_kind_name(options.kind)) + " solver needs an ED graph; model '" +
                model_.info().model + "' has none");
  validate_handles(handles, model_.handle_count(), std::string(solver_kind_name(options.kind)) + " solve");
  SolveResult result;
  result.kind = options.kind;
  result.latent = start;
  if (options.kind != SolverKind::FreeED) {
    LatentSolveReport report;
    result.latent = solve_latent(model_, handles, start, options.learned, &report, &linearisation_);
    result.iterations += report.iterations;
    result.jacobians = report.jacobians;
  }
  result.vertices = model_.decode(result.latent);
  result.nodes = model_.has_ed_graph() ? model_.deformed_nodes(result.latent) : result.vertices;
  const int graph_nodes = model_.has_ed_graph() ? model_.mesh_template().graph.num_nodes() : 0;
  result.ed = NodeTransforms::identity(graph_nodes);
  if (options.kind != SolverKind::Learned) {
    FreeEDSolver& solver = free_ed_for(result.vertices, result.nodes);
    const NodeTransforms start_transforms =
        ed_start && ed_start->num_nodes() == graph_nodes ? *ed_start : NodeTransforms::identity(graph_nodes);
    FreeEDReport report;
    result.ed = solver.solve(handles, start_transforms, options.ed, &report);
    result.iterations += report.iterations;
    result.vertices = solver.mesh(result.ed);
    result.nodes = solver.deformed_nodes(result.ed);
  }
  const HandleResidual residual = handle_residual(handles, result.nodes);
  result.residual_max = residual.max;
  result.residual_mean = residual.mean;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return result;
}

std::vector<float> Editor::reencode(const Vertices& mesh, double* mesh_error) const {
  std::vector<float> best = model_.encode(mesh);  // validates the vertex count and values
  auto error_of = [&](const std::vector<float>& z) { return per_vertex_error(model_.decode(z), mesh).mean(); };
  double best_error = error_of(best);
  if (model_.has_ed_graph()) {
    // The EDL's mesh vertex under node l is not exactly g_l + t_l, so the graph nodes are aimed at
    // nodes + (edited - decoded) at their vertices, and the aim corrected from each new decode.
    const Eigen::VectorXi& node_vertex = model_.mesh_template().graph.node_vertex;
    LatentSolveOptions options;
    options.prior_weight = 0.0;
    for (int round = 0; round < 4; ++round) {
      const Vertices decoded = model_.decode(best), nodes = model_.deformed_nodes(best);
      std::vector<Handle> aims;
      for (int l = 0; l < node_vertex.size(); ++l)
        aims.push_back(target_handle(l, (nodes.row(l) + mesh.row(node_vertex(l)) - decoded.row(node_vertex(l))).transpose()));
      const std::vector<float> refined = solve_latent(model_, aims, best, options);
      const double refined_error = error_of(refined);
      if (!(refined_error < best_error)) break;
      best = refined;
      best_error = refined_error;
    }
  }
  if (mesh_error) *mesh_error = best_error;
  return best;
}

std::optional<Symmetry> model_symmetry(const Model& model, MirrorChoice choice) {
  const MeshTemplate& t = model.mesh_template();
  return template_symmetry(t.mesh.V, model.has_ed_graph() ? t.graph.positions : t.mesh.V, choice);
}

}  // namespace demea::edit
