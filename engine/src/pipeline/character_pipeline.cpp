#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "demea/pipeline/character.hpp"
#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"
#include "demea/data/latent_choice.hpp"
#include "demea/template/template.hpp"
#include "demea/io/tensor_file.hpp"

namespace demea {
namespace {

namespace fs = std::filesystem;

Progress progress_for(const std::function<Progress(CharacterStage)>& stage_progress, CharacterStage stage) {
  return stage_progress ? stage_progress(stage) : Progress{};
}

std::vector<std::string> file_names(const std::vector<std::string>& paths) {
  std::vector<std::string> names;
  for (const auto& path : paths) names.push_back(fs::path(path).filename().string());
  return names;
}

// A dataset from an earlier run serves again only when it was made from the same options.
bool dataset_matches(const std::string& dir, const PoseDatasetOptions& pose, const std::string& asset) {
  if (!fs::exists(fs::path(dir) / "meta.json")) return false;
  try {
    const nlohmann::json p = Dataset::open(dir).meta().provenance;
    const std::string requested = pose.space ? to_string(*pose.space) : "automatic";
    return p.value("asset", "") == fs::path(asset).filename().string() && p.value("seed", uint64_t{0}) == pose.seed &&
           p.value("count", int64_t{0}) == pose.count && p.value("max_degrees", 0.0) == pose.max_degrees * pose.scale &&
           p.value("test_fraction", 0.0) == pose.test_fraction && p.value("use_clips", false) == pose.use_clips &&
           p.value("source_vertices", false) == pose.source_vertices &&
           p.value("pose_space_requested", "") == requested &&
           p.value("correlated_factors", 0) == pose.correlated_factors &&
           p.value("max_skin_stretch", -1.0) == pose.max_skin_stretch &&
           p.value("clip_files", std::vector<std::string>{}) == file_names(pose.clip_files);
  } catch (const Error&) {
    return false;  // unreadable: make it again
  } catch (const nlohmann::json::exception&) {
    return false;  // written by another version: make it again
  }
}

// Training that a time budget ends reports the share of the budget spent (in seconds), not of
// the epoch cap, so that the bar and its ETA mean something.
Progress budget_progress(const Progress& inner, double minutes) {
  Progress progress;
  progress.cancel = inner.cancel;
  const auto start = std::chrono::steady_clock::now();
  const long long budget = std::max(1LL, static_cast<long long>(std::llround(minutes * 60)));
  progress.report = [inner, start, budget](long long, long long, const std::string& status) {
    const auto spent = std::chrono::duration_cast<std::chrono::seconds>(std::chrono::steady_clock::now() - start).count();
    return inner.update(std::min<long long>(spent, budget), budget, status);
  };
  return progress;
}

nlohmann::json pose_report(const nlohmann::json& provenance) {
  nlohmann::json report = nlohmann::json::object();
  for (const char* key : {"pose_space", "pose_space_requested", "pose_space_reason", "pose_space_summary", "clip_frames",
                          "clip_files", "samples", "up_axis", "up_axis_origin", "max_skin_stretch",
                          "skin_stretch_limit"})
    if (provenance.contains(key)) report[key] = provenance[key];
  return report;
}

}  // namespace

const char* stage_name(CharacterStage stage) {
  switch (stage) {
    case CharacterStage::Poses: return "poses";
    case CharacterStage::Check: return "check";
    case CharacterStage::Template: return "template";
    case CharacterStage::Training: return "training";
    case CharacterStage::Baseline: return "baseline";
  }
  return "?";
}

TrainOptions character_training_defaults() {
  TrainOptions training;
  training.minutes = 15;
  training.patience = 10;
  training.learning_rate = 1e-3;
  training.schedule = LearningRateSchedule::LinearOverBudget;
  return training;
}

std::string character_work_dir(const std::string& out) { return out + ".work"; }

CharacterReport build_character_model(const std::string& asset, const std::string& out, const CharacterOptions& options,
                                      const std::function<Progress(CharacterStage)>& stage_progress) {
  if (options.poses < 10) throw Error(asset, "--poses must be at least 10, got " + std::to_string(options.poses));
  CharacterReport report;
  report.bundle = out;
  report.work_dir = character_work_dir(out);
  const std::string data_dir = (fs::path(report.work_dir) / "data").string();
  const std::string template_path = (fs::path(report.work_dir) / "template.demea-template").string();
  // The work folder is kept for "Continue the earlier run"; one this call made is removed again
  // when the asset gives no poses at all (found by Studio's --monkey, issue 31: a session file
  // picked as the asset left an empty `.work` folder beside it).
  const bool fresh_work_dir = !fs::exists(report.work_dir);
  fs::create_directories(report.work_dir);

  PoseDatasetOptions pose;
  pose.count = options.poses;
  pose.scale = options.pose_scale;
  pose.max_skin_stretch = options.max_skin_stretch;
  pose.test_fraction = options.test_fraction;
  pose.seed = options.seed;
  pose.units = options.units;
  pose.use_clips = options.use_clips;
  pose.space = options.pose_space;
  pose.clip_files = options.clip_files;
  pose.source_vertices = true;  // the model, and every export, keep the asset's vertex count
  report.reused_dataset = options.resume && dataset_matches(data_dir, pose, asset);
  if (!report.reused_dataset) {
    fs::remove_all(data_dir);
    try {
      generate_pose_dataset(asset, data_dir, pose, progress_for(stage_progress, CharacterStage::Poses));
    } catch (...) {
      std::error_code error;
      if (fresh_work_dir) fs::remove_all(report.work_dir, error);
      throw;
    }
  }

  const nlohmann::json check = check_dataset(data_dir, progress_for(stage_progress, CharacterStage::Check));
  if (!check.value("ok", false))
    throw Error(data_dir, "the posed dataset of " + asset + " does not pass its check: " + check["errors"].dump());
  const Dataset data = Dataset::open(data_dir);
  report.poses = pose_report(data.meta().provenance);
  const Vertices& rest = data.template_mesh().V;
  report.rest_diagonal = (rest.colwise().maxCoeff() - rest.colwise().minCoeff()).norm();

  MeshTemplate mesh_template;
  if (options.resume && fs::exists(template_path) && fs::last_write_time(template_path) >= fs::last_write_time(fs::path(data_dir) / "template.ply")) {
    mesh_template = load_template(template_path);
    report.reused_template = true;
  } else {
    const Progress progress = progress_for(stage_progress, CharacterStage::Template);
    if (!progress.update(0, 1, "hierarchy, ED graph, spirals")) throw Cancelled();
    TemplateOptions template_options;
    template_options.source = asset;
    mesh_template = build_template(data.template_mesh(), template_options);
    save_template(template_path, mesh_template);
    progress.update(1, 1);
  }
  report.template_summary = template_summary(mesh_template);

  TrainOptions training = options.training;
  training.template_source = template_path;
  training.resume = options.resume;
  if (training.epochs == 0)  // the paper's DFaust and CoMA epochs, unless a budget or plateau ends it
    training.epochs = training.minutes > 0 || training.patience > 0 ? kPlateauEpochCap : 50;
  if (training.network.latent <= 0) {
    report.latent_choice = choose_latent_size(data);
    training.network.latent = report.latent_choice->latent;
  }
  report.latent = training.network.latent;
  const Progress training_progress = progress_for(stage_progress, CharacterStage::Training);
  const bool budgeted = training.epochs == kPlateauEpochCap && training.minutes > 0;
  report.training = train_model(data_dir, mesh_template, out, training,
                                budgeted ? budget_progress(training_progress, training.minutes) : training_progress);
  const nlohmann::json written = TensorFile::load(out).metadata.value("test_errors", nlohmann::json::object());
  report.fit_floor = written.value("fit_floor", nlohmann::json());

  if (options.baseline && training.network.model != "ca") {
    TrainOptions ca = training;
    ca.network.model = "ca";
    ca.network.variant.clear();
    report.baseline_bundle = (fs::path(report.work_dir) / "baseline-ca.demea").string();
    const Progress baseline_progress = progress_for(stage_progress, CharacterStage::Baseline);
    report.baseline = train_model(data_dir, mesh_template, report.baseline_bundle, ca,
                                  budgeted ? budget_progress(baseline_progress, ca.minutes) : baseline_progress);
  }
  return report;
}

}  // namespace demea
