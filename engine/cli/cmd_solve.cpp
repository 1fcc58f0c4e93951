// demea solve: move ED-graph handles of a bundle's pose with the learned, free-ED or hybrid solver.
#include <cmath>
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "demea/edit/editor.hpp"
#include "demea/core/error.hpp"
#include "demea/io/gltf.hpp"
#include "demea/nn/model.hpp"

namespace demea::cli {
namespace {

const char* kUsage =
    "solve FILE.demea --handles H.json [--solver learned|ed|hybrid] [--latent v1,...] [--prior W] "
    "[--mirror auto|x|y|z] --out MESH [--json]";

int run_solve(const Args& args) {
  ArgParser parser(args, kUsage);
  const bool json = parser.flag("--json");
  const std::string handles_path = parser.option("--handles"), out = parser.option("--out");
  const std::string latent_text = parser.option("--latent");
  const std::string mirror_text = parser.option("--mirror");
  edit::SolveOptions options;
  options.kind = edit::parse_solver_kind(parser.option("--solver", "learned"));
  options.learned.prior_weight = parser.double_option("--prior", edit::kDefaultPriorWeight);
  if (!(options.learned.prior_weight >= 0)) throw Error("--prior must be a number >= 0");
  const auto positional = parser.positionals();
  if (positional.size() != 1 || handles_path.empty() || out.empty()) throw Error("usage: demea " + std::string(kUsage));

  const auto model = Model::load(positional[0]);
  std::vector<edit::Handle> handles = edit::load_handles(handles_path);
  edit::validate_handles(handles, model->handle_count(), handles_path);
  // The pose to start from: --latent, or the training mean (the pose Studio opens with).
  std::vector<float> start = latent_text.empty() ? model->latent_stats().mean : parse_float_list("--latent", latent_text);
  if (start.empty()) start.assign(static_cast<size_t>(model->latent_size()), 0.0f);
  if (static_cast<int>(start.size()) != model->latent_size())
    throw Error("--latent has " + std::to_string(start.size()) + " values, " + positional[0] + " expects " +
                std::to_string(model->latent_size()));

  edit::Editor editor(*model);
  const Vertices start_nodes = editor.current_nodes(start);
  edit::hold_pins(handles, start_nodes);  // pins hold the start pose's nodes
  std::optional<edit::Symmetry> symmetry;
  const size_t own_handles = handles.size();
  if (!mirror_text.empty()) {
    symmetry = edit::model_symmetry(*model, edit::parse_mirror_choice(mirror_text));
    if (!symmetry)
      throw Error(positional[0], "--mirror auto: the template has no mirror plane (no plane mirrors it to within " +
                                     std::to_string(std::lround(100 * kMirrorTolerance)) + "% of its size); name one with --mirror x, y or z");
    handles = edit::with_mirrored_handles(handles, *symmetry, start_nodes);
  }
  const edit::SolveResult result = editor.solve(handles, start, options);
  TriMesh mesh;
  mesh.V = result.vertices;
  mesh.F = model->mesh_template().mesh.F;
  save_mesh_in_units(out, mesh, model->info().units);

  if (json) {
    nlohmann::json j = {{"solver", edit::solver_kind_name(result.kind)},
                              {"residual_max", result.residual_max},
                              {"residual_mean", result.residual_mean},
                              {"units", model->info().units},
                              {"iterations", result.iterations},
                              {"seconds", result.seconds},
                              {"latent", result.latent},
                              {"out", out}};
    if (symmetry)
      j["mirror"] = {{"normal", {symmetry->plane.normal.x(), symmetry->plane.normal.y(), symmetry->plane.normal.z()}},
                          {"offset", symmetry->plane.offset},
                          {"error", symmetry->error},
                          {"mirrored_handles", handles.size() - own_handles}};
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << std::setprecision(4) << "wrote " << out << ": " << edit::solver_kind_name(result.kind) << " solve, "
            << handles.size() << " handles" << (symmetry ? " (" + std::to_string(handles.size() - own_handles) + " mirrored)" : "")
            << ", residual max " << result.residual_max << " mean " << result.residual_mean
            << " " << model->info().units << ", " << result.iterations << " iterations, " << result.seconds << " s\n";
  return 0;
}

static Registrar reg({"solve", kUsage, "move ED-graph handles and pins with the learned, free-ED or hybrid solver", run_solve,
     {{"FILE.demea", "", "", "A model bundle with an ED graph"}},
     {{"--handles", "H.json", "required", "Handles and pins: ED-graph nodes and their target positions"},
     {"--solver", "learned|ed|hybrid", "learned", "Latent optimisation, free embedded deformation, or both"},
     {"--latent", "v1,...", "the mean latent", "Latent code to start from"},
     {"--prior", "W", "5", "Weight of the latent prior of the learned solver"},
     {"--mirror", "auto|x|y|z", "off", "Mirror every handle and pin to its counterpart node across the template's mirror plane (auto: detect it)"},
     {"--out", "MESH", "required", "Mesh to write: .obj, .ply or .glb"},
     {"--json", "", "", "Print one JSON object instead of text"}},
     "demea solve hand-demea-8.demea --handles handles.json --out posed.obj"});

}  // namespace
}  // namespace demea::cli
