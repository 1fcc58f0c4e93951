// demea data body: the Red Eclipse player body dataset (downloads redeclipse-data when asked).
#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"

namespace demea::cli {
namespace {

const char* kUsage =
    "data body --out DIR [--download-dir D | --actors DIR] [--seed S] [--extra-identities 4] "
    "[--random-poses 300] [--random-pose-degrees 12]";

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

int run_data_body(const Args& args) {
  ArgParser parser(args, kUsage);
  BodyOptions options;
  const std::string out = parser.option("--out");
  const std::string download_dir = parser.option(
      "--download-dir", (std::filesystem::temp_directory_path() / "demea-redeclipse").string());
  options.actors_dir = parser.option("--actors");
  options.seed = static_cast<uint64_t>(parser.int_option("--seed", 1));
  options.extra_identities = parser.int_option("--extra-identities", options.extra_identities);
  options.random_poses_per_identity = parser.int_option("--random-poses", options.random_poses_per_identity);
  options.random_pose_degrees = parser.double_option("--random-pose-degrees", options.random_pose_degrees);
  if (out.empty()) throw Error("--out DIR is required; usage: demea " + std::string(kUsage));
  if (!parser.positionals().empty()) throw Error("unexpected argument; usage: demea " + std::string(kUsage));
  if (options.extra_identities < 0 || options.random_poses_per_identity < 0)
    throw Error("--extra-identities and --random-poses must not be negative");

  try {
    if (options.actors_dir.empty()) {
      TerminalProgress fetch("redeclipse-data", TerminalProgress::Unit::Bytes);
      options.actors_dir = fetch_redeclipse_actors(download_dir, fetch.progress());
      fetch.finish(options.actors_dir);
    }
    TerminalProgress bar("body");
    const BodyReport r = generate_body_dataset(out, options, bar.progress());
    bar.finish();
    std::cout << "body dataset " << out << "\n"
              << "  model       " << r.vertices << " vertices, " << r.joints << " joints\n"
              << "  clips       " << r.clips << " clips, " << r.clip_frames << " frames\n"
              << "  identities  " << r.identities << " (test: " << join(r.test_identities) << ")\n"
              << "  test clips  " << join(r.test_clips) << "\n";
    if (!r.skipped_clips.empty()) std::cout << "  skipped     " << join(r.skipped_clips) << " (other joint names)\n";
    std::cout << "  meshes      " << r.train << " train, " << r.test << " test (m, y up)\n"
              << "  time        " << r.seconds << " s\n";
  } catch (const Cancelled&) {
    std::cerr << "demea data body: cancelled\n";
    return 130;
  }
  return 0;
}

Registrar reg({"data body", kUsage, "build the Red Eclipse body dataset (identities x clips + random poses)",
               run_data_body,
     {},
     {{"--out", "DIR", "required", "Dataset folder to write"},
     {"--download-dir", "D", "$TMPDIR/demea-redeclipse", "Where the Red Eclipse player models are downloaded"},
     {"--actors", "DIR", "", "Use Red Eclipse actor models already on disk instead of downloading"},
     {"--seed", "S", "1", "Random seed"},
     {"--extra-identities", "N", "4", "Identities derived from male and female by bone-length and girth scaling"},
     {"--random-poses", "N", "300", "Random poses per identity, besides every clip frame"},
     {"--random-pose-degrees", "D", "12", "Standard deviation of the per-joint random rotation"}},
     "demea data body --out body"});

}  // namespace
}  // namespace demea::cli
