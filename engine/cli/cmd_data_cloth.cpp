// demea data cloth: simulate a textureless-cloth-like dataset (31 x 31 sheet, Bullet soft bodies).
#include <iostream>

#include "command.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"

namespace demea::cli {
namespace {

const char* kUsage =
    "data cloth --count N --out DIR [--mode tumbling|held] [--seed S] [--test-fraction 0.18] [--seconds 3] "
    "[--frames-per-sequence 24] [--max-edge-stretch 0.1] [--threads T (0: all cores)]";

int run_data_cloth(const Args& args) {
  ArgParser parser(args, kUsage);
  ClothOptions options;
  options.count = parser.int_option("--count", options.count);
  options.mode = cloth_mode_from_string(parser.option("--mode", "tumbling"));
  options.seed = static_cast<uint64_t>(parser.int_option("--seed", 1));
  options.test_fraction = parser.double_option("--test-fraction", options.test_fraction);
  options.seconds = parser.double_option("--seconds", options.seconds);
  options.frames_per_sequence = parser.int_option("--frames-per-sequence", options.frames_per_sequence);
  options.max_edge_stretch = parser.double_option("--max-edge-stretch", options.max_edge_stretch);
  options.threads = parser.int_option("--threads", 0);
  if (options.threads < 0) throw Error("--threads must not be negative");
  const std::string out = parser.option("--out");
  if (out.empty()) throw Error("--out DIR is required; usage: demea " + std::string(kUsage));
  if (!parser.positionals().empty()) throw Error("unexpected argument; usage: demea " + std::string(kUsage));

  TerminalProgress bar("cloth");
  ClothReport r;
  try {
    r = generate_cloth_dataset(out, options, bar.progress());
  } catch (const Cancelled&) {
    bar.finish("cancelled");
    std::cerr << "demea data cloth: cancelled, nothing written\n";
    return 130;
  }
  bar.finish();
  std::cout << "cloth dataset " << out << " (" << to_string(options.mode) << ")\n"
            << "  sequences  " << r.sequences << " (" << r.train_sequences << " train, "
            << r.test_sequences << " test)\n"
            << "  frames     " << r.simulated_frames << " simulated, " << r.rejected_frames
            << " rejected (edge stretch >= " << options.max_edge_stretch * 100 << "%)\n"
            << "  meshes     " << r.train << " train, " << r.test << " test ("
            << options.resolution * options.resolution << " vertices, mm)\n"
            << "  time       " << r.seconds << " s (" << (r.train + r.test) / r.seconds
            << " meshes/s)\n";
  return 0;
}

Registrar reg({"data cloth", kUsage, "simulate a cloth dataset with Bullet soft bodies", run_data_cloth,
     {},
     {{"--count", "N", "3861", "Accepted meshes in total (train + test)"},
     {"--out", "DIR", "required", "Dataset folder to write"},
     {"--mode", "tumbling|held", "tumbling", "Tumbling: falls onto obstacles, pinned or free, in wind; held: two grips push, pull and turn it in front of the camera"},
     {"--seed", "S", "1", "Random seed"},
     {"--test-fraction", "F", "0.18", "Share of whole sequences held out for testing"},
     {"--seconds", "S", "3", "Simulated time per sequence"},
     {"--frames-per-sequence", "N", "24", "Frames sampled evenly after the first 0.25 s"},
     {"--max-edge-stretch", "X", "0.1", "Keep a frame when every |l - l0| / l0 is below this"},
     {"--threads", "T", "0 (all cores)", "Compute threads for LibTorch and OpenMP"}},
     "demea data cloth --count 2000 --seed 1 --out cloth"});

}  // namespace
}  // namespace demea::cli
