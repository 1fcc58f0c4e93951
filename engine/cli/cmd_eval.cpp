// demea eval and demea compare: per-vertex errors of bundles on a dataset's test split.
#include <iomanip>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "demea/core/error.hpp"
#include "demea/nn/model.hpp"
#include "demea/nn/training.hpp"

namespace demea::cli {
namespace {

const char* kEvalUsage = "eval FILE.demea --data DIR [--fit-samples N] [--json] [--threads T]";

int run_eval(const Args& args) {
  ArgParser parser(args, kEvalUsage);
  const std::string data = parser.option("--data");
  const bool json = parser.flag("--json");
  set_compute_threads(parser.int_option("--threads", 0));
  const int fit_samples = parser.int_option("--fit-samples", 32);  // before positionals(), which rejects what is left
  const auto positional = parser.positionals();
  if (positional.size() != 1 || data.empty()) throw Error("usage: demea " + std::string(kEvalUsage));
  TerminalProgress bar("eval");
  const nlohmann::json result = evaluate_bundle(positional[0], data, fit_samples, bar.progress());
  bar.finish();
  if (json) {
    std::cout << result.dump() << "\n";
    return 0;
  }
  const std::string units = result["units"].get<std::string>();
  std::cout << std::setprecision(6) << positional[0] << " on " << data << " (" << result["samples"]
            << " test samples)\n"
            << "  per-vertex error mean " << result["mean"].get<double>() << " " << units << ", std "
            << result["std"].get<double>() << ", median " << result["median"].get<double>() << ", max "
            << result["max"].get<double>() << "\n"
            << "  edge-length distortion mean " << result["edge_distortion_mean"].get<double>() << "\n"
            << "  artifacts: edge-length change p99 " << result["artifacts"]["edge_change_p99"].get<double>()
            << ", max " << result["artifacts"]["edge_change_max"].get<double>() << "; face-normal angle p95 "
            << result["artifacts"]["normal_deviation_p95_deg"].get<double>() << " deg\n";
  const nlohmann::json regions = result.value("regions", nlohmann::json::object());
  for (const auto& [name, r] : regions.items())
    std::cout << "  " << name << " (" << r["vertices"] << " vertices): error mean " << r["mean"].get<double>() << " "
              << units << "; edge-length change p99 " << r["edge_change_p99"].get<double>() << ", max "
              << r["edge_change_max"].get<double>() << "; face-normal angle p95 "
              << r["normal_deviation_p95_deg"].get<double>() << " deg\n";
  if (result.contains("fit_floor"))
    std::cout << "  fit floor of its ED graph (the best any decoder could do, " << result["fit_floor"]["samples"]
              << " training meshes): mean " << result["fit_floor"]["mean_error"].get<double>() << " " << units
              << ", edge-length change p99 " << result["fit_floor"]["edge_change_p99"].get<double>() << "\n";
  return 0;
}

static Registrar eval_reg({"eval", kEvalUsage, "per-vertex error of a bundle on a dataset's test split", run_eval,
     {{"FILE.demea", "", "", "A model bundle"}},
     {{"--data", "DIR", "required", "Dataset folder whose test split is evaluated"},
     {"--fit-samples", "N", "32 (0: skip)", "Training meshes for the fit floor of a model with an ED graph"},
     {"--json", "", "", "Print one JSON object instead of text"},
     {"--threads", "T", "0 (all cores)", "Compute threads for LibTorch and OpenMP"}},
     "demea eval hand-demea-8.demea --data hand10k"});

}  // namespace
}  // namespace demea::cli
