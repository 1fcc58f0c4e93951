// demea train-image / reconstruct / track / eval-track: meshes from depth maps or RGB images (paper Sec. 5.1,
// 5.2) and tracked, temporally smoothed depth sequences (supplement S.1).
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "demea/core/error.hpp"
#include "demea/io/gltf.hpp"
#include "demea/core/latent_ops.hpp"
#include "demea/reconstruct/image_to_mesh.hpp"
#include "demea/reconstruct/tracking.hpp"
#include "demea/io/sequence_io.hpp"
#include "demea/nn/training.hpp"

namespace demea::cli {
namespace {

const char* kTrainUsage =
    "train-image --bundle AE.demea --images IMGDIR --modality depth|rgb --out D2M.demea [--backbone resnet50|resnet18] "
    "[--width 64|16] [--size 128|256] [--data DIR] [--depth-normalisation range|body-crop] [--epochs E] [--batch-size B] "
    "[--learning-rate LR] [--seed S] [--max-samples M] [--encoder-weights FILE.safetensors] [--resume] [--threads T] "
    "[--device cpu|cuda[:N]]";
const char* kReconstructUsage = "reconstruct D2M.demea IMAGE.png --out MESH";
const char* kTrackUsage = "track D2M.demea FRAME.png... --out ANIM [--alpha A] [--fps F]";
const char* kEvalTrackUsage = "eval-track D2M.demea IMGDIR [--alphas A1,A2,...] [--json]";

int run_train_image(const Args& args) {
  ArgParser parser(args, kTrainUsage);
  ImageTrainOptions options;
  options.autoencoder = parser.option("--bundle");
  options.images = parser.option("--images");
  const std::string out = parser.option("--out");
  options.modality = render::parse_modality(parser.option("--modality", "depth"));
  options.device = parser.option("--device", "cpu");
  // ResNet-50 is the paper's encoder; on a CPU it trains about 3x slower than ResNet-18.
  options.backbone = parse_backbone(parser.option("--backbone", "resnet50"));
  options.width = parser.int_option("--width", 64);
  options.size = parser.int_option("--size", 256);
  options.data_dir = parser.option("--data");
  options.depth_normalisation = render::parse_depth_normalisation(parser.option("--depth-normalisation", "range"));
  options.epochs = parser.int_option("--epochs", 0);
  options.batch_size = parser.int_option("--batch-size", 0);
  options.learning_rate = parser.double_option("--learning-rate", 0);
  options.seed = static_cast<unsigned long long>(parser.int_option("--seed", 1));
  options.max_samples = parser.int_option("--max-samples", 0);
  options.encoder_weights = parser.option("--encoder-weights");
  options.resume = parser.flag("--resume");
  const int threads = parser.int_option("--threads", 0);
  if (!parser.positionals().empty()) throw Error("unexpected argument; usage: demea " + std::string(kTrainUsage));
  if (options.autoencoder.empty() || options.images.empty() || out.empty())
    throw Error("--bundle, --images and --out are required; usage: demea " + std::string(kTrainUsage));
  if (options.epochs < 0 || options.batch_size < 0 || options.learning_rate < 0 || options.max_samples < 0)
    throw Error("--epochs, --batch-size, --learning-rate and --max-samples must not be negative");
  set_compute_threads(threads);

  TerminalProgress bar(std::string("train-image ") + backbone_name(options.backbone));
  const ImageTrainReport report = train_image_model(out, options, bar.progress());
  bar.finish();
  const auto& e = report.test_errors;
  std::cout << std::setprecision(6) << "wrote " << out << " (" << report.epochs_run << " epochs run, " << compute_threads()
            << " threads)\n"
            << "  final train loss " << report.final_train_loss << ", validation error " << report.final_val_error << "\n"
            << "  " << report.samples_per_second << " images/s, " << report.parameters << " parameters\n"
            << "  test error mean " << e.value("mean", 0.0) << " " << e.value("units", "") << ", median "
            << e.value("median", 0.0) << ", max " << e.value("max", 0.0) << " over " << e.value("images", 0) << " images\n"
            << "  loss curve " << loss_curve_path(out) << ", checkpoint " << checkpoint_path(out) << "\n";
  return 0;
}

int run_reconstruct(const Args& args) {
  ArgParser parser(args, kReconstructUsage);
  const std::string out = parser.option("--out");
  const auto positional = parser.positionals();
  if (positional.size() != 2 || out.empty()) throw Error("usage: demea " + std::string(kReconstructUsage));
  const auto model = ImageModel::load(positional[0]);
  TriMesh mesh{model->decode(model->encode_image(positional[1])), model->mesh_template().mesh.F};
  save_mesh_in_units(out, mesh, model->info().units);
  std::cout << "wrote " << out << " (" << mesh.num_vertices() << " vertices)\n";
  return 0;
}

int run_track(const Args& args) {
  ArgParser parser(args, kTrackUsage);
  const std::string out = parser.option("--out");
  const double alpha = parser.double_option("--alpha", 0.5);
  const double fps = parser.double_option("--fps", 30);
  const auto positional = parser.positionals();
  if (positional.size() < 2 || out.empty()) throw Error("a bundle, at least one frame and --out are required; usage: demea " + std::string(kTrackUsage));
  if (!(alpha >= 0 && alpha <= 1)) throw Error("--alpha must be between 0 and 1 (1: no smoothing)");
  if (!(fps > 0)) throw Error("--fps must be positive");
  const auto model = ImageModel::load(positional[0]);
  const std::vector<std::string> frames(positional.begin() + 1, positional.end());
  std::vector<Latent> latents;
  {
    TerminalProgress bar("track");
    latents = encode_frames(*model, frames, bar.progress());
    bar.finish();
  }
  std::vector<Vertices> meshes;
  for (const auto& z : smooth_latents(latents, alpha)) meshes.push_back(model->decode(z));
  const auto written = save_sequence(out, "track", meshes, model->mesh_template().mesh.F, model->info().units, fps);
  std::cout << "wrote " << out << " (" << meshes.size() << " frames, alpha " << alpha << ", " << written.size() << " files)\n";
  return 0;
}

int run_eval_track(const Args& args) {
  ArgParser parser(args, kEvalTrackUsage);
  const bool json = parser.flag("--json");
  std::vector<double> alphas;
  for (float a : parse_float_list("--alphas", parser.option("--alphas", "1,0.5,0.25"))) {
    if (!(a >= 0 && a <= 1)) throw Error("--alphas must lie between 0 and 1 (1: no smoothing)");
    alphas.push_back(a);
  }
  const auto positional = parser.positionals();
  if (positional.size() != 2) throw Error("usage: demea " + std::string(kEvalTrackUsage));
  const auto model = ImageModel::load(positional[0]);
  TrackingEvaluation evaluation;
  {
    TerminalProgress bar("eval-track");
    evaluation = evaluate_tracking(*model, positional[1], alphas, bar.progress());
    bar.finish();
  }
  if (json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& r : evaluation.rows)
      rows.push_back({{"alpha", r.alpha}, {"error", r.error}, {"jitter", r.jitter()},
                      {"predicted_motion", r.predicted_motion}, {"true_motion", r.true_motion}});
    std::cout << nlohmann::json{{"sequences", evaluation.sequences}, {"frames", evaluation.frames},
                                {"units", evaluation.units}, {"alphas", rows}}.dump(1) << "\n";
    return 0;
  }
  const std::string& u = evaluation.units;
  std::cout << evaluation.sequences << " test sequences, " << evaluation.frames << " frames (" << positional[1] << ")\n"
            << "alpha   error " << u << "   jitter " << u << "   motion " << u << " (truth " << u << ")\n" << std::fixed;
  for (const auto& r : evaluation.rows)
    std::cout << std::setprecision(2) << std::setw(5) << r.alpha << std::setprecision(3) << std::setw(11) << r.error
              << std::setw(12) << r.jitter() << std::setw(11) << r.predicted_motion << " (" << r.true_motion << ")\n";
  return 0;
}

static Registrar train_reg({"train-image", kTrainUsage,
     "train a depth- or RGB-to-mesh network: an image encoder in front of a trained autoencoder's decoder", run_train_image,
     {},
     {{"--bundle", "AE.demea", "required", "Trained autoencoder whose decoder starts the training"},
     {"--images", "IMGDIR", "required", "Images from demea data render"},
     {"--modality", "depth|rgb", "depth", "What the images are; must match IMGDIR"},
     {"--out", "D2M.demea", "required", "Bundle to write (with D2M.demea.ckpt and D2M.loss.csv beside it)"},
     {"--backbone", "resnet50|resnet18", "resnet50 (the paper's)", "Image encoder; resnet18 is the lighter CPU choice"},
     {"--width", "CHANNELS", "64 (ResNet's)", "Channels of the first stage, doubled per stage; 16 for a small CPU demo"},
     {"--size", "PIXELS", "256", "Network input size; the images are resampled bilinearly"},
     {"--data", "DIR", "the dataset images.json names", "Dataset the images show"},
     {"--depth-normalisation", "range|body-crop", "range", "[0.3 m, 7 m] to [-1, 1], or S.6's foreground crop for bodies"},
     {"--epochs", "E", "the autoencoder's", "Training epochs"},
     {"--batch-size", "B", "the autoencoder's", "Images per step"},
     {"--learning-rate", "LR", "the autoencoder's", "Adam learning rate"},
     {"--seed", "S", "1", "Random seed (initial weights, image order)"},
     {"--max-samples", "M", "0 (all)", "Train and validate on the first M images only"},
     {"--encoder-weights", "FILE.safetensors", "", "Initial encoder weights (names in docs/reconstruction.md)"},
     {"--resume", "", "", "Continue from D2M.demea.ckpt"},
     {"--threads", "T", "0 (all cores)", "Compute threads for LibTorch"},
     {"--device", "cpu|cuda[:N]", "cpu", "Where tensors live (CUDA needs a CUDA build of LibTorch)"}},
     "demea train-image --bundle hand-demea-32.demea --images hand-depth --modality depth --backbone resnet18 --size 128 --out hand-d2m.demea"});
static Registrar reconstruct_reg({"reconstruct", kReconstructUsage, "reconstruct a mesh from one depth or RGB image",
     run_reconstruct,
     {{"D2M.demea", "", "", "A bundle from demea train-image"},
     {"IMAGE.png", "", "", "16-bit depth PNG in millimetres, or 8-bit RGB PNG, as the bundle expects"}},
     {{"--out", "MESH", "required", "Mesh to write: .obj or .ply (in the bundle's units) or .glb (in metres)"}},
     "demea reconstruct hand-d2m.demea hand-depth/test/000000_00.png --out hand.obj"});
static Registrar track_reg({"track", kTrackUsage,
     "reconstruct a sequence of frames with causal exponential smoothing of the latents", run_track,
     {{"D2M.demea", "", "", "A bundle from demea train-image"},
     {"FRAME.png...", "", "", "The frames in order"}},
     {{"--out", "ANIM", "required", "Animation: .glb, .gltf, .pc2, .mdd, or a folder of OBJ frames"},
     {"--alpha", "A", "0.5", "z_t = A enc(t) + (1 - A) z_(t-1); 1 means no smoothing"},
     {"--fps", "F", "30", "Frames per second of the animation"}},
     "demea track hand-d2m.demea frames/*.png --alpha 0.5 --out track.glb"});
static Registrar eval_track_reg({"eval-track", kEvalTrackUsage,
     "measure the smoothing's jitter and error on the rendered test sequences of an image set", run_eval_track,
     {{"D2M.demea", "", "", "A bundle from demea train-image"},
     {"IMGDIR", "", "", "Images from demea data render of a dataset with test sequences"}},
     {{"--alphas", "A1,A2,...", "1,0.5,0.25", "Smoothing factors to compare (1: none)"},
     {"--json", "", "", "Print one JSON object instead of text"}},
     "demea eval-track cloth-d2m.demea cloth-track --alphas 1,0.5,0.25"});

}  // namespace
}  // namespace demea::cli
