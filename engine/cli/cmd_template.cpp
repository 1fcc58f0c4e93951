// demea template MESH: precompute hierarchy, ED graph, spirals and skinning for a template mesh.
#include <chrono>
#include <iostream>
#include <memory>
#include <utility>

#include "command.hpp"
#include "demea/core/error.hpp"
#include "demea/core/fit_floor.hpp"
#include "demea/core/progress.hpp"
#include "demea/geometry/mesh_topology.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/template/template.hpp"

namespace demea::cli {
namespace {

const char* kUsage =
    "template MESH... [--graph-nodes N] [--placement even|decimation|grid] [--skinning surface|euclidean] "
    "[--fit DATASET [--fit-samples N]] [--out FILE] [--json]";

// One mesh: the summary, or (with `report_failure`) a summary of why a loaded mesh cannot serve.
// Load errors always throw: a file nobody can read has no size to report.
// What a template is worth before any training: how evenly its nodes cover the mesh, how much
// skinning weight crosses gaps, and (with a dataset) the fit floor.
constexpr int kBarFromVertices = 100000;

struct Diagnostics {
  std::string fit_dataset;
  int fit_samples = 64;
};

// One bar over build_template's stages and then the command's own (saving, coverage, leaks), or
// none (smaller meshes finish within seconds); Ctrl-C cancels at the next stage or the end.
class StageBar {
 public:
  explicit StageBar(bool shown) : bar_(shown ? std::make_unique<TerminalProgress>("template") : nullptr) {}
  StageBar(const StageBar&) = delete;  // the template's reports refer to this object
  StageBar& operator=(const StageBar&) = delete;

  Progress template_stages() {
    if (!bar_) return {};
    Progress part = bar_->progress();
    part.report = [this, whole = bar_->progress()](long long done, long long total, const std::string& status) {
      template_stages_ = total;
      // The template's last report ("done") would end the bar while the command goes on.
      if (done == total) return !whole.cancelled();
      return whole.update(done, total + kOwnStages, status);
    };
    return part;
  }
  void stage(const char* name) {
    if (bar_ && !bar_->progress().update(template_stages_ + own_done_++, template_stages_ + kOwnStages, name))
      throw Cancelled();
  }
  void finish() {
    if (!bar_) return;
    if (bar_->progress().cancelled()) throw Cancelled();
    bar_->finish();
  }

 private:
  static constexpr int kOwnStages = 3;
  std::unique_ptr<TerminalProgress> bar_;
  long long template_stages_ = 0;
  int own_done_ = 0;
};

nlohmann::json template_of(const std::string& path, TemplateOptions options, const std::string& out,
                           bool report_failure, MeshTemplate* built, const Diagnostics& diagnostics) {
  const auto start = std::chrono::steady_clock::now();
  options.source = path;
  // Loaded as every other command loads it (welded at load), so templates and datasets made from
  // the same file agree vertex for vertex; the welds made at load count as welded vertices.
  TriMesh stored = load_mesh(path, template_vertex_order());
  const int stored_vertices = stored.num_vertices();
  const TriMesh mesh = weld_as_loaded(std::move(stored), path);
  MeshTemplate& t = *built;
  StageBar bar(mesh.num_vertices() >= kBarFromVertices);
  options.progress = bar.template_stages();
  try {
    t = build_template(mesh, options);
  } catch (const Error& e) {
    if (!report_failure) throw;
    nlohmann::json failure = mesh_topology(mesh).report();
    failure.update({{"mesh", path}, {"vertices", mesh.num_vertices()}, {"error", e.what()},
                    {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}});
    return failure;
  }
  bar.stage("saving");
  if (!out.empty()) save_template(out, t);
  bar.stage("coverage");
  nlohmann::json summary = template_summary(t);
  summary["welded_vertices"] = summary["welded_vertices"].get<int>() + stored_vertices - t.mesh.num_vertices();
  summary["mesh"] = path;
  bar.stage("leaks");
  summary["skinning_leaks"] = skinning_leak_fraction(t.hierarchy.levels[0], t.skinning, t.graph.positions, t.graph.node_vertex);
  bar.finish();
  if (!diagnostics.fit_dataset.empty()) {
    FitFloorOptions fit;
    fit.samples = diagnostics.fit_samples;
    const FitFloor floor = fit_floor_on_dataset(t, diagnostics.fit_dataset, fit);
    summary["fit_floor"] = to_json(floor);
    summary["fit_floor"]["dataset"] = diagnostics.fit_dataset;
  }
  summary["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!out.empty()) summary["out"] = out;
  return summary;
}

void print_summary(const nlohmann::json& summary, const MeshTemplate& t) {
  std::cout << "template " << summary["mesh"].get<std::string>() << "\n"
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
            << "  placement       " << summary["placement"].get<std::string>() << ", coverage: farthest vertex "
            << summary["coverage"]["farthest"].get<double>() << " node spacings from a node\n"
            << "  skinning        " << summary["skinning"].get<std::string>() << ", " << t.skinning.k()
            << " nodes per vertex, sigma " << t.skinning.sigma << ", " << 100.0 * summary["skinning_leaks"].get<double>()
            << "% of vertices leak weight across gaps\n"
            << "  time            " << summary["seconds"] << " s\n";
  if (summary.contains("fit_floor")) {
    const auto& f = summary["fit_floor"];
    std::cout << "  fit floor       mean error " << f["mean_error"].get<double>() << ", edge-change p99 "
              << f["edge_change_p99"].get<double>() << ", median node rotation " << f["median_node_rotation_deg"].get<double>()
              << " deg (" << f["samples"] << " training meshes of " << f["dataset"].get<std::string>() << ")\n";
  }
  if (summary.contains("out")) std::cout << "  written to      " << summary["out"].get<std::string>() << "\n";
  if (summary["coverage"]["poor"].get<bool>())
    std::cerr << "warning: the ED graph covers " << summary["mesh"].get<std::string>() << " poorly: a vertex lies "
              << summary["coverage"]["farthest"].get<double>() << " node spacings from every node (more than "
              << GraphCoverage::poor << "); try --placement even or more --graph-nodes\n";
}

int run_templates(const std::vector<std::string>& positional, const TemplateOptions& options, const std::string& out,
                  bool json, const Diagnostics& diagnostics, MeshTemplate& t);

// Several meshes (JSON only) give one line each, a file that fails to load included ({"mesh",
// "load_error"}), so a corpus runs in one process; the exit code is 1 when any mesh failed.
int run_template(const Args& args) {
  ArgParser parser(args, kUsage);
  TemplateOptions options;
  options.graph_nodes = parser.int_option("--graph-nodes", 0);
  if (parser.has_option("--placement")) options.placement = parse_node_placement(parser.option("--placement"));
  options.skinning = parse_skinning_kind(parser.option("--skinning", "surface"));
  Diagnostics diagnostics;
  diagnostics.fit_dataset = parser.option("--fit");
  diagnostics.fit_samples = parser.int_option("--fit-samples", 64);
  const std::string out = parser.option("--out");
  const bool json = parser.flag("--json");
  const auto positional = parser.positionals();
  if (positional.empty()) throw Error("expects a mesh file; usage: demea " + std::string(kUsage));
  if (positional.size() > 1 && (!json || !out.empty()))
    throw Error("several meshes need --json and no --out; usage: demea " + std::string(kUsage));

  MeshTemplate t;
  try {
    return run_templates(positional, options, out, json, diagnostics, t);
  } catch (const Cancelled&) {
    std::cerr << "demea template: cancelled\n";
    return 130;
  }
}

int run_templates(const std::vector<std::string>& positional, const TemplateOptions& options, const std::string& out,
                  bool json, const Diagnostics& diagnostics, MeshTemplate& t) {
  if (positional.size() == 1) {
    const nlohmann::json summary = template_of(positional[0], options, out, json, &t, diagnostics);
    if (json) std::cout << summary.dump() << std::endl;
    else print_summary(summary, t);
    return summary.contains("error") ? 1 : 0;
  }
  bool all_built = true;
  for (const std::string& path : positional) {
    nlohmann::json line;
    try {
      line = template_of(path, options, "", true, &t, diagnostics);
    } catch (const Error& e) {
      line = {{"mesh", path}, {"load_error", e.what()}};
    }
    all_built = all_built && !line.contains("error") && !line.contains("load_error");
    std::cout << line.dump() << std::endl;  // flushed: a crash later keeps the lines so far
  }
  return all_built ? 0 : 1;
}

Registrar reg({"template", kUsage, "compute hierarchy, ED graph, spirals and skinning of a template mesh",
               run_template,
     {{"MESH...", "", "", "Template meshes; several need --json and no --out"}},
     {{"--graph-nodes", "N", "0 (from the hierarchy)", "ED-graph nodes"},
     {"--placement", "even|decimation|grid", "grid for a grid sheet, else even", "How the ED-graph nodes are placed: farthest-point samples along the surface, the paper's quadric decimation, or a sheet's regular sub-grid"},
     {"--skinning", "surface|euclidean", "surface", "Skinning weights over distances along the surface, or the paper's straight-line distances"},
     {"--fit", "DATASET", "", "Also measure the fit floor: the best any decoder could reach with this graph on the dataset's training meshes"},
     {"--fit-samples", "N", "64", "Training meshes the fit floor uses"},
     {"--out", "FILE", "", "Template file to write"},
     {"--json", "", "", "Print one JSON object instead of text"}},
     "demea template /usr/share/demea/hand/generic-hand-left.glb"});

}  // namespace
}  // namespace demea::cli
