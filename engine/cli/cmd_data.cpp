// demea data check | import-meshes | import-dfaust | hand | pose
#include <iostream>

#include "command.hpp"
#include "demea/data/dataset.hpp"
#include "demea/data/dataset_import.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"
#include "demea/core/progress.hpp"

namespace demea::cli {
namespace {

uint64_t seed_option(ArgParser& args) {
  const std::string text = args.option("--seed", "0");
  char* end = nullptr;
  const unsigned long long value = std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || text[0] == '-') throw Error("--seed expects a non-negative integer, got '" + text + "'");
  return value;
}

std::string required_out(ArgParser& args) {
  const std::string out = args.option("--out");
  if (out.empty()) throw Error("--out DIR is required; usage: demea " + args.usage());
  return out;
}

void print_split(const char* name, const nlohmann::json& split) {
  std::cout << name << ": " << split["samples"].get<long long>() << " samples, " << split["identities"].size()
            << " identities, " << split["sequences"].get<long long>() << " sequences\n";
  for (const auto& [identity, count] : split["identities"].items())
    std::cout << "  " << identity << ": " << count.get<long long>() << "\n";
}

int run_check(const Args& raw) {
  ArgParser args(raw, "data check DIR [--json] [--units m|cm|mm]");
  const bool json = args.flag("--json");
  const std::string units = args.option("--units", "m");
  const auto positional = args.positionals();
  if (positional.size() != 1) throw Error("usage: demea " + args.usage());
  nlohmann::json report;
  {
    TerminalProgress bar("checking");
    report = check_dataset(positional[0], units, bar.progress());
    bar.finish();
  }
  if (json) {
    std::cout << report.dump(2) << "\n";
  } else if (report.contains("train")) {
    std::cout << positional[0] << ": " << report["vertices"] << " vertices, " << report["faces"] << " faces, units "
              << report["units"].get<std::string>() << (report["has_meta"].get<bool>() ? "" : " (no meta.json)") << "\n";
    print_split("train", report["train"]);
    print_split("test", report["test"]);
    std::cout << "validation: " << report["validation"]["kind"].get<std::string>() << ", "
              << report["validation"]["samples"] << " of the training samples\n";
  }
  for (const auto& error : report["errors"]) std::cerr << "error: " << error.get<std::string>() << "\n";
  if (!json) std::cout << (report["ok"].get<bool>() ? "ok\n" : "FAILED\n");
  return report["ok"].get<bool>() ? 0 : 1;
}

int run_import_meshes(const Args& raw) {
  ArgParser args(raw, "data import-meshes DIR --out OUT [--test PATTERN...] [--coma-split] [--units m|cm|mm]");
  MeshFolderImportOptions options;
  const std::string out = required_out(args);
  options.test_patterns = args.options("--test");
  options.coma_split = args.flag("--coma-split");
  options.units = args.option("--units", "m");
  const auto positional = args.positionals();
  if (positional.size() != 1) throw Error("usage: demea " + args.usage());
  TerminalProgress bar("importing");
  const auto summary = import_mesh_folder(positional[0], out, options, bar.progress());
  bar.finish();
  std::cout << out << ": " << summary["train"] << " train, " << summary["test"] << " test samples of "
            << summary["vertices"] << " vertices\n";
  return 0;
}

int run_import_dfaust(const Args& raw) {
  ArgParser args(raw, "data import-dfaust FILE.hdf5... --out OUT");
  const std::string out = required_out(args);
  const auto files = args.positionals();
  if (files.empty()) throw Error("usage: demea " + args.usage());
  TerminalProgress bar("importing");
  const auto summary = import_dfaust(files, out, bar.progress());
  bar.finish();
  std::cout << out << ": " << summary["train"] << " train, " << summary["test"] << " test samples of "
            << summary["vertices"] << " vertices\n";
  return 0;
}

int run_hand(const Args& raw) {
  ArgParser args(raw, "data hand --count N --out DIR [--seed S] [--identities K] [--test-fraction 0.1] [--asset GLB]");
  HandDatasetOptions options;
  options.count = args.int_option("--count", 10000);
  options.identities = args.int_option("--identities", 5);
  options.test_fraction = args.double_option("--test-fraction", 0.1);
  options.seed = seed_option(args);
  options.asset_path = args.option("--asset");
  const std::string out = required_out(args);
  if (!args.positionals().empty()) throw Error("usage: demea " + args.usage());
  TerminalProgress bar("hands");
  generate_hand_dataset(out, options, bar.progress());
  bar.finish("written to " + out);
  return 0;
}

const char* kPoseUsage =
    "data pose ASSET --count N --out DIR [--pose-space clips|random|limits|correlated|symmetric] [--clips FILE]... "
    "[--no-clips] [--scale S] [--max-stretch S] [--seed S] [--test-fraction 0.1] [--units m|cm|mm]";

int run_pose(const Args& raw) {
  ArgParser args(raw, kPoseUsage);
  PoseDatasetOptions options;
  options.count = args.int_option("--count", 1000);
  options.scale = args.double_option("--scale", 1.0);
  options.max_skin_stretch = args.double_option("--max-stretch", 0.25);
  options.test_fraction = args.double_option("--test-fraction", 0.1);
  options.seed = seed_option(args);
  options.units = args.option("--units", "m");
  options.use_clips = !args.flag("--no-clips");
  if (args.has_option("--pose-space")) options.space = pose_space_from_string(args.option("--pose-space"));
  options.clip_files = args.options("--clips");
  const std::string out = required_out(args);
  const auto positional = args.positionals();
  if (positional.size() != 1) throw Error("usage: demea " + args.usage());
  TerminalProgress bar("poses");
  generate_pose_dataset(positional[0], out, options, bar.progress());
  const nlohmann::json provenance = Dataset::open(out).meta().provenance;
  bar.finish("written to " + out + ": pose space " + provenance.value("pose_space", "?") + " (" +
             provenance.value("pose_space_reason", "") + "), " + std::to_string(provenance.value("clip_frames", 0)) +
             " clip frames, up " + provenance.value("up_axis", "?") + " (" + provenance.value("up_axis_origin", "") + ")");
  return 0;
}

const Registrar check_command({"data check", "data check DIR [--json] [--units m|cm|mm]",
                               "validate a dataset folder and print counts per split and identity", run_check,
     {{"DIR", "", "", "Dataset folder (train.npy, test.npy, template, meta.json)"}},
     {{"--json", "", "", "Print one JSON object instead of text"},
     {"--units", "m|cm|mm", "m", "Units of the input meshes"}},
     "demea data check hand10k"});
const Registrar import_meshes_command({"data import-meshes",
                                       "data import-meshes DIR --out OUT [--test PATTERN...] [--coma-split] [--units m|cm|mm]",
                                       "dataset from a folder tree of registered meshes (CoMA layout)", run_import_meshes,
     {{"DIR", "", "", "Folder tree of registered meshes with one topology (CoMA layout: identity/sequence/frame)"}},
     {{"--out", "OUT", "required", "Dataset folder to write"},
     {"--test", "PATTERN", "", "Path pattern of test samples; repeatable"},
     {"--coma-split", "", "", "CoMA's split: every 10th sequence of each identity is test"},
     {"--units", "m|cm|mm", "m", "Units of the meshes"}},
     "demea data import-meshes coma/ --out coma-data --coma-split --units m"});
const Registrar import_dfaust_command({"data import-dfaust", "data import-dfaust FILE.hdf5... --out OUT",
                                       "dataset from DFaust registrations with the paper's split", run_import_dfaust,
     {{"FILE.hdf5...", "", "", "DFaust registration files (registrations_m.hdf5, registrations_f.hdf5)"}},
     {{"--out", "OUT", "required", "Dataset folder to write"}},
     "demea data import-dfaust registrations_m.hdf5 registrations_f.hdf5 --out dfaust"});
const Registrar hand_command({"data hand",
                              "data hand --count N --out DIR [--seed S] [--identities K] [--test-fraction 0.1] [--asset GLB]",
                              "synthetic hands (WebXR generic hand, LBS, anatomical limits) in mm", run_hand,
     {},
     {{"--count", "N", "10000", "Samples to generate"},
     {"--out", "DIR", "required", "Dataset folder to write"},
     {"--seed", "S", "0", "Random seed; the same seed and count give the same dataset"},
     {"--identities", "K", "5", "Hand shapes"},
     {"--test-fraction", "F", "0.1", "Share of samples in the test split"},
     {"--asset", "GLB", "the shipped WebXR generic left hand", "Rigged hand asset"}},
     "demea data hand --count 10000 --seed 1 --out hand10k"});
const Registrar pose_command({"data pose", kPoseUsage,
                              "poses of any skinned asset: its clips, or drawn from a pose space", run_pose,
     {{"ASSET", "", "", "Any rigged asset"}},
     {{"--count", "N", "1000", "Poses to generate (with clips: at most this many frames)"},
     kPoseSpaceOption,
     kClipsOption,
     kNoClipsOption,
     {"--out", "DIR", "required", "Dataset folder to write"},
     {"--scale", "S", "1.0", "Scale of the drawn rotations (+-30 degrees x S per joint axis)"},
     kMaxStretchOption,
     {"--seed", "S", "0", "Random seed"},
     {"--test-fraction", "F", "0.1", "Share of samples in the test split"},
     {"--units", "m|cm|mm", "m", "Units of the asset"}},
     "demea data pose robot.glb --count 1000 --out robot-poses"});

}  // namespace
}  // namespace demea::cli
