#pragma once
// From a rigged asset to an editable model in one call: pose the rig, check the dataset, build the
// template, train, evaluate, write the bundle. The command line (`demea character`) and Studio
// (File > New model from character) run this same function.
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "demea/data/latent_choice.hpp"
#include "demea/data/pose_space.hpp"
#include "demea/core/progress.hpp"
#include "demea/nn/training.hpp"

namespace demea {

enum class CharacterStage { Poses, Check, Template, Training, Baseline };
// "poses", "check", "template", "training", "baseline"
const char* stage_name(CharacterStage stage);

// How a character model trains unless told otherwise: a laptop's budget of 15 minutes (the
// characters issue), ended earlier by a plateau of 10 epochs, at Adam 1e-3 decaying linearly over
// the budget (or over the epochs, where Studio's dialog sets fewer). Not the paper's constant 1e-4
// (kept by demea train for Table 2): on BCN_Epileptic, 4 minutes of one core side by side,
// held-out mean / edge-change p99: constant 1e-4 1.70% of the diagonal / 0.81, constant 3e-4
// 0.81% / 0.54, constant 1e-3 0.85% / 0.54, linear 1e-3 0.40% / 0.41.
TrainOptions character_training_defaults();

struct CharacterOptions {
  int poses = 2000;                  // samples in all (train + test)
  double test_fraction = 0.1;
  double pose_scale = 1.0;           // times the +-30 degree box per joint axis
  double max_skin_stretch = 0.25;    // drawn poses eased toward rest beyond it (PoseDatasetOptions)
  bool use_clips = true;             // the asset's animation frames join the drawn poses
  std::optional<PoseSpace> pose_space;  // empty: automatic (default_pose_space in generators.hpp)
  std::vector<std::string> clip_files;  // more clips for the rig (load_clips_onto)
  std::string units = "m";           // the asset's units, recorded in the bundle
  uint64_t seed = 0;
  // Model, latent (0 or less: chosen from the pose data, choose_latent_size), epochs (0: 50, or
  // with a time budget or patience kPlateauEpochCap, so that they decide), minutes, patience,
  // batch size, seed. Defaults: character_training_defaults().
  TrainOptions training = character_training_defaults();
  bool resume = false;               // reuse a finished dataset and template, continue training
  // Also train the CA baseline on the same split, latent and budget (the run takes twice as long),
  // so that the summary says what the ED graph gains on this rig.
  bool baseline = false;
};

// Epochs at most when a time budget or a plateau is to end training (epochs 0 with minutes or
// patience): only a bound, so that a run without either still ends.
constexpr int kPlateauEpochCap = 10000;

struct CharacterReport {
  std::string bundle;
  std::string work_dir;              // dataset and template, beside the bundle
  nlohmann::json template_summary;
  TrainReport training;
  bool reused_dataset = false, reused_template = false;
  // The dataset's pose space as its provenance records it: pose_space, pose_space_requested,
  // pose_space_reason, pose_space_summary, clip_frames, samples, up_axis, up_axis_origin.
  nlohmann::json poses;
  int latent = 0;                            // the latent trained
  double rest_diagonal = 0;                  // of the rest pose's bounding box, for relative errors
  nlohmann::json fit_floor;                  // the bundle's test_errors.fit_floor (EDL models), or null
  std::optional<LatentChoice> latent_choice;  // set when it was chosen from the pose data
  std::optional<TrainReport> baseline;         // the CA baseline (options.baseline), its bundle in baseline_bundle
  std::string baseline_bundle;                 // OUT.work/baseline-ca.demea
};

// Where the intermediate files of `out` live: OUT.work/ (data/, template.demea-template).
std::string character_work_dir(const std::string& out);

// Runs every stage; `stage_progress(stage)` gives the Progress for that stage (a terminal bar, a
// dialog), and a Progress that cancels stops the run with Cancelled at the next safe point. With
// options.resume a dataset whose provenance matches the options and a template that loads are
// reused, and training continues from its checkpoint, so a killed run picks up where it was.
// Throws demea::Error naming the asset when it has no rig to pose or no mesh that can serve.
CharacterReport build_character_model(const std::string& asset, const std::string& out, const CharacterOptions& options,
                                      const std::function<Progress(CharacterStage)>& stage_progress = {});

}  // namespace demea
