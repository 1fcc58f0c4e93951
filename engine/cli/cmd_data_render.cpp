// demea data render: depth or RGB images of a dataset's meshes for the image-to-mesh networks.
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "demea/core/error.hpp"
#include "demea/render/dataset_images.hpp"

namespace demea::cli {
namespace {

const char* kUsage =
    "data render DIR --modality depth|rgb --out IMGDIR [--size 256] [--views K] [--noise none|kinect] [--seed S] "
    "[--spread DEGREES] [--fov DEGREES] [--max-samples M]";

int run_render(const Args& args) {
  ArgParser parser(args, kUsage);
  render::RenderOptions options;
  options.modality = render::parse_modality(parser.option("--modality", "depth"));
  options.sampling.size = parser.int_option("--size", 256);
  options.views = parser.int_option("--views", 1);
  options.noise = render::parse_sensor_noise(parser.option("--noise", "none"));
  const int seed = parser.int_option("--seed", 0);
  if (seed < 0) throw Error("--seed must not be negative");
  options.seed = static_cast<uint64_t>(seed);
  options.sampling.spread_degrees = parser.double_option("--spread", options.sampling.spread_degrees);
  options.sampling.fov_degrees = parser.double_option("--fov", options.sampling.fov_degrees);
  options.max_samples = parser.int_option("--max-samples", 0);
  const std::string out = parser.option("--out");
  const auto positional = parser.positionals();
  if (positional.size() != 1 || out.empty()) throw Error("DIR and --out IMGDIR are required; usage: demea " + std::string(kUsage));

  TerminalProgress bar(std::string("render ") + render::modality_name(options.modality));
  render::RenderReport report;
  try {
    report = render::render_dataset(positional[0], out, options, bar.progress());
  } catch (const Cancelled&) {
    bar.finish("cancelled");
    std::cerr << "demea data render: cancelled; run the same command again to render the images still missing\n";
    return 130;
  }
  bar.finish();
  std::cout << "wrote " << out << ": " << report.images << " images (" << report.rendered << " rendered now) in "
            << std::setprecision(3) << report.seconds << " s\n";
  return 0;
}

const Registrar render_command({"data render", kUsage, "render depth or RGB images of a dataset's meshes from random views",
     run_render,
     {{"DIR", "", "", "Dataset folder (train.npy, test.npy, template, meta.json)"}},
     {{"--modality", "depth|rgb", "depth", "16-bit depth PNGs in millimetres, or Lambertian-shaded 8-bit RGB"},
     {"--out", "IMGDIR", "required", "Image folder to write (layout: docs/reconstruction.md)"},
     {"--size", "PIXELS", "256", "Width and height of the images"},
     {"--views", "K", "1", "Random views per mesh"},
     {"--noise", "none|kinect", "none", "Kinect-like depth noise: dropped grazing pixels, depth-dependent noise, quantisation"},
     {"--seed", "S", "0", "Random seed; each image's view depends on the seed, split, sample and view only"},
     {"--spread", "DEGREES", "30", "Largest angle between a view and the mesh's facing axis (180: any direction)"},
     {"--fov", "DEGREES", "60", "Horizontal field of view of the pinhole camera"},
     {"--max-samples", "M", "0 (all)", "Render the first M samples of each split only"}},
     "demea data render hand10k --modality depth --views 1 --out hand10k-depth"});

}  // namespace
}  // namespace demea::cli
