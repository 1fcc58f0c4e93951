// demea character ASSET --out MODEL.demea: a rigged asset to a trained, evaluated bundle.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "command.hpp"
#include "demea/pipeline/character.hpp"
#include "demea/core/error.hpp"
#include "demea/data/pose_space.hpp"
#include "demea/nn/training.hpp"

namespace demea::cli {
namespace {

const char* kUsage =
    "character ASSET --out MODEL.demea [--poses N] [--pose-space clips|random|limits|correlated|symmetric] "
    "[--clips FILE]... [--latent N] [--minutes M] [--patience P] [--epochs E] [--learning-rate LR] "
    "[--lr-schedule constant|linear-over-budget] [--model demea|ca|mca|fca|fced] "
    "[--units m|cm|mm] [--scale S] [--max-stretch S] "
    "[--seed S] [--no-clips] [--baseline] [--threads T] [--resume] [--json]";

// "correlated (automatic: 0 clip frames, fewer than 100; 9 limb chains, 8 factors)"
std::string pose_space_line(const nlohmann::json& poses) {
  std::string line = poses.value("pose_space", "?") + " (" + poses.value("pose_space_reason", "");
  const nlohmann::json summary = poses.value("pose_space_summary", nlohmann::json::object());
  std::string details;
  for (const auto& [key, value] : summary.items())
    details += (details.empty() ? "" : ", ") + key + " " + (value.is_string() ? value.get<std::string>() : value.dump());
  if (!details.empty()) line += "; " + details;
  return line + "), " + std::to_string(poses.value("samples", 0)) + " poses, " +
         std::to_string(poses.value("clip_frames", 0)) + " of them clip frames";
}

// "within 0.25: 1845 of 1899 drawn poses eased (median share 0.64); 49 joints with a short reach"
std::string skin_line(const nlohmann::json& poses) {
  const nlohmann::json limit = poses.value("skin_stretch_limit", nlohmann::json::object());
  if (limit.empty()) return "as drawn (no stretch limit)";
  std::ostringstream line;
  line << std::setprecision(3) << "stretch within " << poses.value("max_skin_stretch", 0.0) << ": "
       << limit.value("eased_poses", 0) << " of " << limit.value("drawn_poses", 0) << " drawn poses eased (median share "
       << limit.value("median_ease", 1.0) << "), " << limit.value("joints_with_short_reach", 0)
       << " joints with a short reach";
  return line.str();
}

std::string latent_line(const CharacterReport& report) {
  if (!report.latent_choice) return std::to_string(report.latent) + " (--latent)";
  const LatentChoice& c = *report.latent_choice;
  std::ostringstream line;
  line << c.latent << " (chosen: " << c.components << " principal components explain " << std::setprecision(3)
       << 100 * c.share << "% of the vertex variance of " << c.samples << " training poses; " << c.latent
       << " explain " << std::setprecision(4) << 100 * c.explained << "%)";
  return line.str();
}

std::string training_line(const CharacterReport& report, const TrainOptions& training) {
  std::ostringstream line;
  line << report.training.epochs_run << " epochs run (last " << report.training.last_epoch << "; ";
  if (training.epochs > 0) line << "at most " << training.epochs << ", ";
  if (training.minutes > 0) line << "budget " << std::setprecision(3) << training.minutes << " min";
  else line << "no budget";
  line << ", patience " << training.patience << "; stopped by " << stop_reason_name(report.training.stop_reason)
       << "), final loss " << std::setprecision(4)
       << report.training.final_train_loss << ", validation error " << report.training.final_val_error;
  return line.str();
}

// The graph's own error on a few training meshes, below which no decoder gets (demea/core/fit_floor.hpp).
std::string fit_floor_line(const nlohmann::json& f, double diagonal) {
  if (!f.is_object()) return "";
  std::ostringstream line;
  line << "  fit floor  mean " << std::setprecision(4) << f.value("mean_error", 0.0) << " ("
       << std::setprecision(3) << 100 * f.value("mean_error", 0.0) / std::max(diagonal, 1e-300)
       << "% of the diagonal), edge-change p99 " << f.value("edge_change_p99", 0.0) << " (" << f.value("samples", 0)
       << " training poses)\n";
  return line.str();
}

// "CA: test error mean 0.0123 m (0.68% of the diagonal), edge-change p99 0.9, normal deviation p95 30 deg; 12 epochs"
std::string baseline_line(const CharacterReport& report) {
  if (!report.baseline) return "";
  const nlohmann::json& e = report.baseline->test_errors;
  const nlohmann::json artifacts = e.value("artifacts", nlohmann::json::object());
  std::ostringstream line;
  line << "  baseline   CA: test error mean " << std::setprecision(6) << e.value("mean", 0.0) << " " << e.value("units", "")
       << " (" << std::setprecision(3) << 100 * e.value("mean", 0.0) / std::max(report.rest_diagonal, 1e-300)
       << "% of the diagonal), edge-change p99 " << artifacts.value("edge_change_p99", 0.0) << ", normal deviation p95 "
       << artifacts.value("normal_deviation_p95_deg", 0.0) << " deg; " << report.baseline->epochs_run << " epochs ("
       << report.baseline_bundle << ")\n";
  return line.str();
}

nlohmann::json baseline_json(const CharacterReport& report) {
  if (!report.baseline) return nullptr;
  return {{"model", "ca"},
          {"bundle", report.baseline_bundle},
          {"epochs_run", report.baseline->epochs_run},
          {"test_errors", report.baseline->test_errors}};
}

nlohmann::json latent_json(const CharacterReport& report) {
  nlohmann::json j = {{"size", report.latent}, {"chosen", report.latent_choice.has_value()}};
  if (report.latent_choice)
    j.update({{"components", report.latent_choice->components},
              {"share", report.latent_choice->share},
              {"explained", report.latent_choice->explained},
              {"samples", report.latent_choice->samples}});
  return j;
}

int run_character(const Args& args) {
  ArgParser parser(args, kUsage);
  CharacterOptions options;
  const std::string out = parser.option("--out");
  options.poses = parser.int_option("--poses", 2000);
  options.pose_scale = parser.double_option("--scale", 1.0);
  options.max_skin_stretch = parser.double_option("--max-stretch", 0.25);
  options.units = parser.option("--units", "m");
  options.seed = static_cast<uint64_t>(parser.int_option("--seed", 0));
  options.use_clips = !parser.flag("--no-clips");
  if (parser.has_option("--pose-space")) options.pose_space = pose_space_from_string(parser.option("--pose-space"));
  options.clip_files = parser.options("--clips");
  options.resume = parser.flag("--resume");
  options.baseline = parser.flag("--baseline");
  options.training.network.model = parser.option("--model", "demea");
  options.training.network.latent = parser.int_option("--latent", 0);
  options.training.epochs = parser.int_option("--epochs", 0);
  options.training.minutes = parser.double_option("--minutes", options.training.minutes);
  options.training.patience = parser.int_option("--patience", options.training.patience);
  options.training.learning_rate = parser.double_option("--learning-rate", options.training.learning_rate);
  if (parser.has_option("--lr-schedule")) options.training.schedule = parse_schedule(parser.option("--lr-schedule"));
  const int threads = parser.int_option("--threads", 0);
  const bool json = parser.flag("--json");
  const auto positional = parser.positionals();
  if (positional.size() != 1 || out.empty()) throw Error("expects one asset and --out; usage: demea " + std::string(kUsage));
  if (options.training.epochs < 0) throw Error("--epochs must be positive");
  if (!(options.training.minutes >= 0) || options.training.patience < 0)
    throw Error("--minutes and --patience must not be negative");
  if (parser.has_option("--latent") && options.training.network.latent < 1) throw Error("--latent must be at least 1");
  if (!options.training.network.uses_edl()) options.training.network.variant.clear();
  set_compute_threads(threads);

  std::unique_ptr<TerminalProgress> bar;
  const auto stage_progress = [&](CharacterStage stage) {
    if (bar) bar->finish();
    bar = std::make_unique<TerminalProgress>(stage_name(stage));
    return bar->progress();
  };
  const CharacterReport report = build_character_model(positional[0], out, options, stage_progress);
  if (bar) bar->finish();

  const nlohmann::json& e = report.training.test_errors;
  if (json) {
    std::cout << nlohmann::json{{"asset", positional[0]},
                                {"bundle", out},
                                {"work_dir", report.work_dir},
                                {"template", report.template_summary},
                                {"poses", report.poses},
                                {"latent", latent_json(report)},
                                {"rest_diagonal", report.rest_diagonal},
                                {"fit_floor", report.fit_floor},
                                {"epochs_run", report.training.epochs_run},
                                {"final_train_loss", report.training.final_train_loss},
                                {"test_errors", e},
                                {"reused_dataset", report.reused_dataset},
                                {"reused_template", report.reused_template},
                                {"baseline", baseline_json(report)}}
                     .dump()
              << "\n";
    return 0;
  }
  const nlohmann::json& t = report.template_summary;
  std::cout << std::setprecision(6) << "wrote " << out << "\n"
            << "  poses      " << pose_space_line(report.poses) << "\n"
            << "  skin       " << skin_line(report.poses) << "\n"
            << "  up axis    " << report.poses.value("up_axis", "?") << " (" << report.poses.value("up_axis_origin", "")
            << ")\n"
            << "  latent     " << latent_line(report) << "\n"
            << "  template   " << t["vertices"] << " vertices, " << t["parts"] << " parts, levels "
            << t["levels"].dump() << ", " << t["graph_nodes"] << " graph nodes\n"
            << "  training   " << training_line(report, options.training) << "\n"
            << "  test error mean " << e.value("mean", 0.0) << " " << e.value("units", "") << " ("
            << std::setprecision(3) << 100 * e.value("mean", 0.0) / std::max(report.rest_diagonal, 1e-300)
            << "% of the rest pose's diagonal), median " << std::setprecision(6)
            << e.value("median", 0.0) << ", max " << e.value("max", 0.0) << " (" << e.value("samples", 0) << " poses)\n"
            << "  artifacts  edge-change p99 " << std::setprecision(3)
            << e.value("artifacts", nlohmann::json::object()).value("edge_change_p99", 0.0) << ", normal deviation p95 "
            << e.value("artifacts", nlohmann::json::object()).value("normal_deviation_p95_deg", 0.0) << " deg\n"
            << fit_floor_line(report.fit_floor, report.rest_diagonal) << baseline_line(report)
            << "  dataset and template in " << report.work_dir << "\n";
  return 0;
}

Registrar reg({"character", kUsage, "pose a rigged asset, build its template, train and evaluate a model", run_character,
     {{"ASSET", "", "", "A rigged asset (glTF, FBX, IQM, ... with a skeleton and skin weights)"}},
     {{"--out", "MODEL.demea", "required", "Bundle to write; its work folder (dataset, template) is MODEL.demea.work"},
     {"--poses", "N", "2000", "Poses to generate (clip frames first, then drawn poses); with clips at most this many frames"},
     kPoseSpaceOption,
     kClipsOption,
     {"--latent", "N", "chosen from the poses (8, 16, 32 or 64)",
      "Latent size; by default the principal components that explain 99% of the training poses' vertex variance, "
      "rounded up"},
     {"--minutes", "M", "15", "Training time budget: no epoch starts that would end after M minutes (0: none)"},
     {"--patience", "P", "10", "Stop once the validation error has not improved for P epochs (0: off)"},
     {"--epochs", "E", "0 (until the plateau or the budget; 50 without either)", "Training epochs at most"},
     {"--learning-rate", "LR", "0.001", "Adam learning rate (demea train keeps the paper's 0.0001)"},
     {"--lr-schedule", "constant|linear-over-budget", "linear-over-budget",
      "Learning rate over the run: fixed, or falling linearly to the end of its --minutes or --epochs, whichever comes first"},
     {"--model", "demea|ca|mca|fca|fced", "demea", "Architecture: DEMEA or a baseline"},
     {"--units", "m|cm|mm", "m", "Units of the asset"},
     {"--scale", "S", "1.0", "Scale of the drawn joint rotations (+-30 degrees x S)"},
     kMaxStretchOption,
     {"--seed", "S", "0", "Random seed of the poses"},
     kNoClipsOption,
     {"--baseline", "", "", "Also train the CA baseline on the same split, latent and budget, and print its figures beside "
      "the model's (twice the time)"},
     {"--resume", "", "", "Reuse a matching dataset and template in the work folder and resume training"},
     {"--threads", "T", "0 (all cores)", "Compute threads for LibTorch and OpenMP"},
     {"--json", "", "", "Print one JSON object instead of text"}},
     "demea character robot.glb --out robot.demea --clips robot-walk.glb --pose-space clips"});

}  // namespace
}  // namespace demea::cli
