// demea train: trains an autoencoder on a dataset and writes a .demea bundle.
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "demea/core/error.hpp"
#include "demea/nn/training.hpp"

namespace demea::cli {
namespace {

const char* kUsage =
    "train --data DIR --template TEMPLATE_OR_MESH --model demea|ca|mca|fca|fced [--variant edl|gl|lp] [--rotation euler|quaternion|6d] "
    "[--conv spiral|spectral] --latent N [--epochs E | --steps S] [--minutes M] [--patience P] [--threads T] --out FILE.demea [--resume] [--seed S] "
    "[--max-samples M] [--batch-size B] [--learning-rate LR] [--lr-schedule constant|linear-over-budget] "
    "[--device cpu|cuda[:N]] "
    "[--world-size N --rank R --master ADDR:PORT] [--dist-timeout SECONDS]";

// --master ADDR:PORT; the address may be a host name or an IPv4 address.
void parse_master(const std::string& text, DistributedOptions& options) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw Error("--master '" + text + "': expected ADDR:PORT, for example 127.0.0.1:29500");
  options.master_addr = text.substr(0, colon);
  try {
    size_t used = 0;
    options.master_port = std::stoi(text.substr(colon + 1), &used);
    if (used != text.size() - colon - 1) throw std::invalid_argument("port");
  } catch (const std::exception&) {
    throw Error("--master '" + text + "': the port is not a number");
  }
}

int run_train(const Args& args) {
  ArgParser parser(args, kUsage);
  const std::string data = parser.option("--data"), template_path = parser.option("--template"),
                    out = parser.option("--out");
  TrainOptions options;
  options.network.model = parser.option("--model", "demea");
  options.network.variant = parser.option("--variant", "edl");
  options.network.rotation = parse_rotation(parser.option("--rotation", "euler"));
  options.network.conv = parser.option("--conv", "spiral");
  options.network.latent = parser.int_option("--latent", 0);
  options.epochs = parser.int_option("--epochs", 0);
  options.steps = parser.int_option("--steps", 0);
  options.minutes = parser.double_option("--minutes", 0.0);
  options.patience = parser.int_option("--patience", 0);
  if (options.steps > 0 && options.epochs > 0) throw Error("give --epochs or --steps, not both");
  options.seed = static_cast<unsigned long long>(parser.int_option("--seed", 1));
  options.max_samples = parser.int_option("--max-samples", 0);
  options.batch_size = parser.int_option("--batch-size", 8);
  options.learning_rate = parser.double_option("--learning-rate", 1e-4);
  if (parser.has_option("--lr-schedule")) options.schedule = parse_schedule(parser.option("--lr-schedule"));
  options.resume = parser.flag("--resume");
  const int threads = parser.int_option("--threads", 0);
  options.device = parser.option("--device", "cpu");
  // The environment (WORLD_SIZE, RANK, MASTER_ADDR, MASTER_PORT) first; options override it.
  options.distributed = DistributedOptions::from_environment();
  options.distributed.world_size = parser.int_option("--world-size", options.distributed.world_size);
  options.distributed.rank = parser.int_option("--rank", options.distributed.rank);
  options.distributed.timeout_s = parser.int_option("--dist-timeout", options.distributed.timeout_s);
  if (parser.has_option("--master")) parse_master(parser.option("--master"), options.distributed);
  options.distributed.validate();
  check_device(options.device);
  if (!parser.positionals().empty()) throw Error("unexpected argument; usage: demea " + std::string(kUsage));
  if (data.empty() || template_path.empty() || out.empty() || options.network.latent <= 0)
    throw Error("--data, --template, --latent and --out are required; usage: demea " + std::string(kUsage));
  if (options.epochs < 0) throw Error("--epochs must be positive");
  if (!options.network.uses_edl()) options.network.variant.clear();
  options.template_source = template_path;
  set_compute_threads(threads);

  const MeshTemplate t = load_or_build_template(template_path);
  TerminalProgress bar("train " + options.network.model);
  const TrainReport report = train_model(data, t, out, options, bar.progress());
  bar.finish();
  if (options.distributed.rank != 0) {
    std::cout << "rank " << options.distributed.rank << " of " << options.distributed.world_size << ": "
              << report.epochs_run << " epochs run, final train loss " << report.final_train_loss << ", "
              << std::setprecision(4) << report.samples_per_second << " samples/s over all ranks"
              << " (rank 0 writes " << out << ")\n";
    return 0;
  }
  const auto& e = report.test_errors;
  std::cout << std::setprecision(6) << "wrote " << out << " (" << report.epochs_run << " epochs run, "
            << compute_threads() << " threads)\n"
            << "  final train loss " << report.final_train_loss << ", validation error " << report.final_val_error << "\n"
            << "  " << report.samples_per_second << " samples/s over " << options.distributed.world_size << " rank(s), "
            << report.parameters << " parameters\n"
            << "  test error mean " << e.value("mean", 0.0) << " " << e.value("units", "") << ", median "
            << e.value("median", 0.0) << ", max " << e.value("max", 0.0) << "\n"
            << "  loss curve " << loss_curve_path(out) << ", checkpoint " << checkpoint_path(out) << "\n";
  return 0;
}

static Registrar reg({"train", kUsage, "train an autoencoder (DEMEA or a baseline) and write a .demea bundle", run_train,
     {},
     {{"--data", "DIR", "required", "Dataset folder"},
     {"--template", "TEMPLATE_OR_MESH", "required", "A template from demea template, or a mesh to build one from"},
     {"--model", "demea|ca|mca|fca|fced", "demea", "Architecture: DEMEA or a baseline"},
     {"--variant", "edl|gl|lp", "edl", "DEMEA's deformation layer variant"},
     {"--rotation", "euler|quaternion|6d", "euler (the paper's)", "How the EDL decodes node rotations (variant edl)"},
     {"--conv", "spiral|spectral", "spiral", "Graph convolution"},
     {"--latent", "N", "required", "Latent size"},
     {"--epochs", "E", "0 (the dataset preset, else 50)", "Training epochs"},
     {"--steps", "S", "0 (use --epochs)", "Optimisation steps instead of epochs (whole epochs: the paper trains the cloth about 120k steps, SynHand5M 340k)"},
     {"--minutes", "M", "0 (no limit)", "Time budget: no epoch starts that would end after M minutes"},
     {"--patience", "P", "0 (off)", "Stop once the validation error has not improved for P epochs"},
     {"--out", "FILE.demea", "required", "Bundle to write (with FILE.demea.ckpt and FILE.loss.csv beside it)"},
     {"--resume", "", "", "Continue from FILE.demea.ckpt"},
     {"--seed", "S", "1", "Random seed"},
     {"--max-samples", "M", "0 (all)", "Train on the first M samples only"},
     {"--batch-size", "B", "8", "Batch size"},
     {"--learning-rate", "LR", "0.0001", "Adam learning rate"},
     {"--lr-schedule", "constant|linear-over-budget", "constant (the paper's)",
      "Learning rate over the run: fixed, or falling linearly to the end of its --minutes or --epochs, whichever comes first"},
     {"--threads", "T", "0 (all cores)", "Compute threads for LibTorch and OpenMP"},
     {"--device", "cpu|cuda[:N]", "cpu", "Where tensors live (CUDA needs a CUDA build of LibTorch)"},
     {"--world-size", "N", "1 ($WORLD_SIZE)", "Processes training together; each takes its part of every batch"},
     {"--rank", "R", "0 ($RANK)", "This process's rank, 0..N-1; rank 0 writes the bundle and checkpoints"},
     {"--master", "ADDR:PORT", "127.0.0.1:29500 ($MASTER_ADDR, $MASTER_PORT)", "Where rank 0 hosts the rendezvous"},
     {"--dist-timeout", "SECONDS", "120", "Longest wait for another rank before giving up with an error"}},
     "demea train --data hand10k --template hand10k/template.ply --model demea --latent 8 --out hand.demea"});

}  // namespace
}  // namespace demea::cli
