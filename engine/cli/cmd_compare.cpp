// demea compare: one Markdown table of several bundles on the same test split (like Table 2).
#include <iomanip>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/nn/model.hpp"
#include "demea/nn/training.hpp"

namespace demea::cli {
namespace {

const char* kUsage = "compare FILE.demea... --data DIR [--fit-samples N] [--threads T]";

std::string method_name(const BundleInfo& info) {
  std::string name = info.model == "demea" ? "DEMEA" : info.model;
  if (info.model != "demea")
    for (auto& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (!info.variant.empty() && info.variant != "edl") name += " w/ " + info.variant;
  if (const std::string rotation = info.architecture.value("rotation", "euler"); rotation != "euler")
    name += " w/ " + rotation;
  if (info.conv == "spectral" && info.model != "fca" && info.model != "fced") name += " (spectral)";
  return name;
}

int run_compare(const Args& args) {
  ArgParser parser(args, kUsage);
  const std::string data = parser.option("--data");
  set_compute_threads(parser.int_option("--threads", 0));
  const int fit_samples = parser.int_option("--fit-samples", 32);
  const auto bundles = parser.positionals();
  if (bundles.empty() || data.empty()) throw Error("usage: demea " + std::string(kUsage));
  std::ostringstream table;
  table << std::fixed << std::setprecision(4);
  std::string units;
  // The extremities' columns appear when the dataset names that region (meta.json "regions").
  const bool extremities = Dataset::open(data).meta().regions.count("extremities") > 0;
  table << "| method | latent | mean | std | median | max | edge distortion | edge change p99 | edge change max | "
           "normal p95 (deg) | fit floor mean | fit floor edge change p99 |"
        << (extremities ? " extremities mean | extremities edge change p99 | extremities normal p95 (deg) |" : "")
        << " bundle |\n|---|---|---|---|---|---|---|---|---|---|---|---|" << (extremities ? "---|---|---|" : "") << "---|\n";
  for (const auto& path : bundles) {
    const auto model = Model::load(path);
    const nlohmann::json e = evaluate_bundle(path, data, fit_samples);
    units = e["units"].get<std::string>();
    table << "| " << method_name(model->info()) << " | " << model->latent_size() << " | " << e["mean"].get<double>()
          << " | " << e["std"].get<double>() << " | " << e["median"].get<double>() << " | " << e["max"].get<double>()
          << " | " << e["edge_distortion_mean"].get<double>() << " | " << e["artifacts"]["edge_change_p99"].get<double>()
          << " | " << e["artifacts"]["edge_change_max"].get<double>() << " | "
          << e["artifacts"]["normal_deviation_p95_deg"].get<double>() << " | ";
    // The graph's floor: how much of the gap to a perfect reconstruction the graph itself leaves.
    if (e.contains("fit_floor"))
      table << e["fit_floor"]["mean_error"].get<double>() << " | " << e["fit_floor"]["edge_change_p99"].get<double>() << " | ";
    else
      table << "- | - | ";
    if (extremities) {
      const auto& x = e["regions"]["extremities"];
      table << x["mean"].get<double>() << " | " << x["edge_change_p99"].get<double>() << " | "
            << x["normal_deviation_p95_deg"].get<double>() << " | ";
    }
    table << path << " |\n";
  }
  std::cout << "Average per-vertex errors on the test split of " << data << " (in " << units << ")\n\n"
            << table.str();
  return 0;
}

static Registrar reg({"compare", kUsage, "compare bundles on one dataset in a Markdown table", run_compare,
     {{"FILE.demea...", "", "", "Bundles to compare, all trained on meshes of the dataset's template"}},
     {{"--data", "DIR", "required", "Dataset folder whose test split is evaluated"},
     {"--fit-samples", "N", "32 (0: skip)", "Training meshes for the fit floor of each model with an ED graph"},
     {"--threads", "T", "0 (all cores)", "Compute threads for LibTorch and OpenMP"}},
     "demea compare hand-demea-8.demea hand-ca-8.demea --data hand10k"});

}  // namespace
}  // namespace demea::cli
