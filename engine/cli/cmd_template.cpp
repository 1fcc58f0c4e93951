// demea template MESH: precompute hierarchy, ED graph, spirals and skinning for a template mesh.
#include <chrono>
#include <iostream>

#include "command.hpp"
#include "demea/error.hpp"
#include "demea/geometry/mesh_topology.hpp"
#include "demea/mesh_io.hpp"
#include "demea/template.hpp"

namespace demea::cli {
namespace {

const char* kUsage = "template MESH [--graph-nodes N] [--out FILE] [--json]";

int run_template(const Args& args) {
  ArgParser parser(args, kUsage);
  TemplateOptions options;
  options.graph_nodes = parser.int_option("--graph-nodes", 0);
  const std::string out = parser.option("--out");
  const bool json = parser.flag("--json");
  const auto positional = parser.positionals();
  if (positional.size() != 1) throw Error("expects one mesh file; usage: demea " + std::string(kUsage));

  const auto start = std::chrono::steady_clock::now();
  options.source = positional[0];
  // Loaded as every other command loads it (welded at load), so templates and datasets made from
  // the same file agree vertex for vertex; the welds made at load count as welded vertices.
  LoadOptions as_stored;
  as_stored.weld = false;
  const int stored_vertices = load_mesh(positional[0], as_stored).num_vertices();
  const TriMesh mesh = load_mesh(positional[0]);
  MeshTemplate t;
  try {
    t = build_template(mesh, options);
  } catch (const Error& e) {
    if (!json) throw;
    // Scripts (the corpus table) learn why a loaded mesh could not serve, with its size.
    const MeshTopology topology = mesh_topology(mesh);
    nlohmann::json failure = topology.report();
    failure.update({{"mesh", positional[0]}, {"vertices", mesh.num_vertices()}, {"error", e.what()}});
    std::cout << failure.dump() << "\n";
    return 1;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!out.empty()) save_template(out, t);

  nlohmann::json summary = template_summary(t);
  summary["welded_vertices"] = summary["welded_vertices"].get<int>() + stored_vertices - t.mesh.num_vertices();
  summary["mesh"] = positional[0];
  summary["seconds"] = seconds;
  if (!out.empty()) summary["out"] = out;
  if (json) {
    std::cout << summary.dump() << "\n";
    return 0;
  }
  std::cout << "template " << positional[0] << "\n"
            << "  vertices        " << summary["vertices"] << " (" << summary["faces"] << " faces)\n"
            << "  levels          " << summary["levels"].dump() << "\n"
            << "  ED graph        level " << t.graph_level << ", " << t.graph.num_nodes() << " nodes, "
            << t.graph.edges.rows() << " edges\n"
            << "  parts           " << summary["parts"] << ", " << summary["boundary_edges"] << " boundary edges, "
            << summary["nonmanifold_edges"] << " non-manifold edges\n"
            << "  hygiene         " << summary["welded_vertices"] << " welded vertices, " << summary["unreferenced_vertices"]
            << " unreferenced vertices, " << summary["removed_faces"] << " faces removed\n"
            << "  level targets   " << summary["level_targets"].dump() << "\n"
            << "  spiral lengths  " << summary["spiral_lengths"].dump() << "\n"
            << "  skinning        " << t.skinning.k() << " nodes per vertex, sigma " << t.skinning.sigma << "\n"
            << "  time            " << seconds << " s\n";
  if (!out.empty()) std::cout << "  written to      " << out << "\n";
  return 0;
}

Registrar reg({"template", kUsage, "compute hierarchy, ED graph, spirals and skinning of a template mesh",
               run_template});

}  // namespace
}  // namespace demea::cli
