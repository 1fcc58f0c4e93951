#pragma once
// Training and evaluating the autoencoders (paper Sec. 3.4, 4.1, 4.2) without exposing LibTorch.
// The CLI and Studio call these; the networks themselves live in engine/src/nn.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "demea/core/progress.hpp"
#include "demea/template/template.hpp"

namespace demea {

// Architecture of one autoencoder. Encoder: one downsampling module (graph conv + ELU, then
// downsample) per hierarchy level below the coarsest, flatten, FC + ELU to the latent. Decoder:
// FC + ELU to the coarsest level, upsampling modules (upsample, conv + ELU), two refinement
// convs + ELU, and a final conv without activation.
// How an EDL decoder's per-node outputs become rotations: the paper's Euler angles (3 numbers,
// with a singularity and wrap-around), a normalised quaternion (4) or the 6D form of Zhou et al.
// 2019 (two 3-vectors, Gram-Schmidt; continuous everywhere). Zero outputs give the identity.
enum class Rotation { Euler, Quaternion, SixD };
std::string rotation_name(Rotation rotation);  // "euler", "quaternion", "6d"
// Throws demea::Error naming the choices for another name.
Rotation parse_rotation(const std::string& name);
int rotation_channels(Rotation rotation);  // 3, 4, 6

struct NetworkConfig {
  std::string model = "demea";   // "demea", "ca", "mca", "fca", "fced"
  std::string variant = "edl";   // EDL models: "edl", "gl" or "lp"; "" for the others
  std::string conv = "spiral";   // "spiral" or "spectral"
  Rotation rotation = Rotation::Euler;  // variant "edl" only
  int latent = 32;
  std::vector<int> encoder_widths = {16, 32, 64, 128};     // conv outputs on levels 0, 1, 2, 3
  std::vector<int> decoder_widths = {128, 64, 32, 32, 16};  // coarsest FC features, then levels 3..0
  int chebyshev_order = 6;         // spectral convs, except the last two layers:
  int refine_chebyshev_order = 2;

  bool uses_edl() const { return model == "demea" || model == "fced"; }
  // Throws demea::Error when a name or size is not valid.
  void validate() const;
  // The widths for a template of `levels` hierarchy levels: these, when they fit (levels - 1
  // encoder and `levels` decoder widths); the paper's tables (the defaults above, for five levels)
  // extended by 128-wide layers on the extra coarse levels when the template has more levels
  // (demea/template/template.hpp gives meshes over about 20k vertices six or more); otherwise a
  // demea::Error asking for widths that fit.
  NetworkConfig fitted_to_levels(int levels) const;
  nlohmann::json to_json() const;
  static NetworkConfig from_json(const nlohmann::json& j, const std::string& source);
};

// Data-parallel training over several processes, on one machine or many (PyTorch's c10d with the
// Gloo backend). Every rank runs train_model with the same data, template and options except
// `rank`; rank 0 hosts the rendezvous at master_addr:master_port and alone writes files.
struct DistributedOptions {
  int world_size = 1, rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  int timeout_s = 120;  // longest wait for a peer, at the rendezvous and in every collective
  // Throws demea::Error for a rank outside [0, world_size), a port outside 1..65535 and so on.
  void validate() const;
  // WORLD_SIZE, RANK, MASTER_ADDR and MASTER_PORT (the variables PyTorch's launchers set) where
  // they are set, else the values of `defaults`. Throws demea::Error for a malformed value.
  static DistributedOptions from_environment(const DistributedOptions& defaults);
  static DistributedOptions from_environment();
};

// Where tensors live: "cpu" or "cuda[:N]". Throws demea::Error at once for a device this
// LibTorch build cannot use (Debian's is CPU-only).
void check_device(const std::string& device);

// How the Adam learning rate moves during training. Constant: the paper's fixed rate.
// LinearOverBudget: each epoch's rate is the base rate times the share of the run still ahead
// when it starts (at least 2%): of its epochs, or of its time budget (minutes > 0) where that is
// smaller, so a run ends at a small rate whichever limit ends it (linear decay to the budget, as in
// Li et al., "Budgeted Training", ICLR 2020). A plateau (patience) ends it only once the rate has
// fallen to half the base rate.
enum class LearningRateSchedule { Constant, LinearOverBudget };
const char* schedule_name(LearningRateSchedule schedule);  // "constant", "linear-over-budget"
// Throws demea::Error naming the value and the choices.
LearningRateSchedule parse_schedule(const std::string& name);

struct TrainOptions {
  NetworkConfig network;
  int epochs = 0;           // 0: the preset for the dataset (epoch_preset), else 50
  // > 0: train for this many optimisation steps instead (whole epochs: the epochs that reach it),
  // so runs on datasets of other sizes compare at the paper's step counts.
  long long steps = 0;
  // > 0: a time budget in minutes for the epochs: no epoch starts that the last one's duration
  // says would end past it. patience > 0: stop once the validation error has not improved on its
  // best for that many epochs (a plateau). Either way the bundle holds the last epoch run.
  double minutes = 0;
  int patience = 0;
  int batch_size = 8;
  double learning_rate = 1e-4, beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;
  LearningRateSchedule schedule = LearningRateSchedule::Constant;
  unsigned long long seed = 1;
  long long max_samples = 0;  // 0: all training samples
  bool resume = false;        // continue from OUT and OUT.ckpt
  std::string template_source;  // provenance only
  DistributedOptions distributed;  // batch_size is per rank: the step's batch is world_size x batch_size
  std::string device = "cpu";
};

// Paper epochs per dataset name found in the dataset's provenance or folder name: dfaust 50,
// hand 30, coma 50, cloth 300; 0 when none matches.
int epoch_preset(const std::string& dataset_name);

// Why training ended: all its epochs (or steps) ran, the time budget would have run out, or the
// validation error reached a plateau (TrainOptions::minutes, patience).
enum class StopReason { Epochs, Budget, Plateau };
const char* stop_reason_name(StopReason reason);  // "epochs", "budget", "plateau"

struct TrainReport {
  int epochs_run = 0, last_epoch = 0;
  StopReason stop_reason = StopReason::Epochs;
  // Training samples per second over all ranks, measured over the optimisation steps of the
  // epochs run (not the validation, evaluation or file writes).
  double samples_per_second = 0;
  int64_t parameters = 0;  // trainable numbers; each rank sends about this many floats per step
  double final_train_loss = 0, final_val_error = 0;
  nlohmann::json test_errors;
};

// Trains on the dataset in `data_dir` and writes the bundle `out` after every epoch (atomically),
// the optimizer state beside it in `out + ".ckpt"` and the loss curve in `loss_curve_path(out)`.
// With options.resume it continues after the last completed epoch. Deterministic for a seed and
// thread count. Throws Cancelled when progress asks to stop (the last epoch's checkpoint remains).
TrainReport train_model(const std::string& data_dir, const MeshTemplate& mesh_template,
                        const std::string& out, const TrainOptions& options,
                        const Progress& progress = {});

std::string checkpoint_path(const std::string& bundle_path);
std::string loss_curve_path(const std::string& bundle_path);

// Per-vertex Euclidean error over a dataset's test split in the dataset's units:
// {"mean","std","median","max","rms","units","samples","edge_distortion_mean"}.
nlohmann::json evaluate_model(const std::string& bundle_path, const std::string& data_dir,
                              const Progress& progress = {});

// What `demea eval --json` prints: evaluate_model, plus "fit_floor" (demea/core/fit_floor.hpp, to_json)
// of the bundle's ED graph on `fit_samples` training meshes for a model with an ED graph (DEMEA,
// FCED) when fit_samples > 0. The CLI's eval and compare and the Python module's evaluate use it.
nlohmann::json evaluate_bundle(const std::string& bundle_path, const std::string& data_dir, int fit_samples,
                               const Progress& progress = {});

// Intra-op threads for LibTorch; <= 0 means the number of cores.
void set_compute_threads(int threads);
int compute_threads();

}  // namespace demea
