// demea train: trains an autoencoder on a dataset and writes a .demea bundle.
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "demea/error.hpp"
#include "demea/training.hpp"

namespace demea::cli {
namespace {

const char* kUsage =
    "train --data DIR --template TEMPLATE_OR_MESH --model demea|ca|mca|fca|fced [--variant edl|gl|lp] "
    "[--conv spiral|spectral] --latent N [--epochs E] [--threads T] --out FILE.demea [--resume] [--seed S] "
    "[--max-samples M] [--batch-size B] [--learning-rate LR]";

int run_train(const Args& args) {
  ArgParser parser(args, kUsage);
  const std::string data = parser.option("--data"), template_path = parser.option("--template"),
                    out = parser.option("--out");
  TrainOptions options;
  options.network.model = parser.option("--model", "demea");
  options.network.variant = parser.option("--variant", "edl");
  options.network.conv = parser.option("--conv", "spiral");
  options.network.latent = parser.int_option("--latent", 0);
  options.epochs = parser.int_option("--epochs", 0);
  options.seed = static_cast<unsigned long long>(parser.int_option("--seed", 1));
  options.max_samples = parser.int_option("--max-samples", 0);
  options.batch_size = parser.int_option("--batch-size", 8);
  options.learning_rate = parser.double_option("--learning-rate", 1e-4);
  options.resume = parser.flag("--resume");
  const int threads = parser.int_option("--threads", 0);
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
  const auto& e = report.test_errors;
  std::cout << std::setprecision(6) << "wrote " << out << " (" << report.epochs_run << " epochs run, "
            << compute_threads() << " threads)\n"
            << "  final train loss " << report.final_train_loss << ", validation error " << report.final_val_error << "\n"
            << "  test error mean " << e.value("mean", 0.0) << " " << e.value("units", "") << ", median "
            << e.value("median", 0.0) << ", max " << e.value("max", 0.0) << "\n"
            << "  loss curve " << loss_curve_path(out) << ", checkpoint " << checkpoint_path(out) << "\n";
  return 0;
}

static Registrar reg({"train", kUsage, "train an autoencoder (DEMEA or a baseline) and write a .demea bundle", run_train});

}  // namespace
}  // namespace demea::cli
