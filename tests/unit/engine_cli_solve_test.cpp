// The `demea solve` and `demea bundle inspect` command line contract on the shipped demo hand:
// JSON keys, the written mesh, pins, and one-line errors naming the bad file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/nn/model.hpp"

namespace {

const std::string kHand = std::string(DEMEA_RESOURCE_DIR) + "/models/hand-demea-8.demea";

using demea::testing::CliRun;
using demea::testing::run_cli;

std::string temp(const std::string& name) { return demea::testing::temp_path("solve_" + name); }

nlohmann::json inspect() {
  const CliRun r = run_cli("bundle inspect " + kHand + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

TEST(CliSolve, BundleInspectListsGraphVertexIndicesAndPositions) {
  const auto j = inspect();
  ASSERT_TRUE(j.contains("graph_vertex_indices"));
  ASSERT_TRUE(j.contains("graph_positions"));
  const auto& indices = j["graph_vertex_indices"];
  const auto& positions = j["graph_positions"];
  EXPECT_EQ(indices.size(), j["template"]["graph_nodes"].get<size_t>());
  EXPECT_EQ(positions.size(), indices.size());
  EXPECT_EQ(positions[0].size(), 3u);
  EXPECT_TRUE(std::is_sorted(indices.begin(), indices.end()));
}

TEST(CliSolve, DragWithPinsWritesTheMeshAndReportsTheContractKeys) {
  const auto info = inspect();
  const auto& positions = info["graph_positions"];
  const int nodes = static_cast<int>(positions.size());
  // Pins hold the start pose (the mean latent), not the template; the target pulls the template
  // position of node 10 by 2% of the graph's extent along x.
  double low[3] = {1e300, 1e300, 1e300}, high[3] = {-1e300, -1e300, -1e300};
  for (const auto& p : positions)
    for (int c = 0; c < 3; ++c) low[c] = std::min(low[c], p[c].get<double>()), high[c] = std::max(high[c], p[c].get<double>());
  const double extent = high[0] - low[0];
  const double diagonal = std::hypot(high[0] - low[0], high[1] - low[1], high[2] - low[2]);
  nlohmann::json handles = nlohmann::json::array();
  handles.push_back({{"node", 10},
                     {"target", {positions[10][0].get<double>() + 0.02 * extent, positions[10][1].get<double>(),
                                 positions[10][2].get<double>()}}});
  for (int l = 0; l < nodes; l += 9) handles.push_back({{"node", l}, {"pin", true}});
  const std::string h = temp("handles.json"), out = temp("solved.obj");
  std::ofstream(h) << handles.dump();
  // The free-ED solver alone is tested in the library (engine_edit_test); here learned and hybrid.
  for (const char* solver : {"learned", "hybrid"}) {
    std::remove(out.c_str());
    const CliRun r = run_cli("solve " + kHand + " --handles " + h + " --solver " + solver + " --out " + out + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const char* key : {"residual_max", "residual_mean", "iterations", "seconds", "latent"})
      EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["solver"], solver);
    EXPECT_EQ(j["latent"].size(), info["latent"].get<size_t>());
    EXPECT_LE(j["residual_mean"].get<double>(), j["residual_max"].get<double>());
    if (std::string(solver) != "learned") {
      // Free ED meets handles to 1e-4 of the mesh's diagonal, a little more than the nodes'.
      EXPECT_LT(j["residual_max"].get<double>(), 2e-4 * diagonal) << solver;
    }
    demea::LoadOptions options;
    options.weld = false;
    const demea::TriMesh mesh = demea::load_mesh(out, options);
    EXPECT_EQ(mesh.num_vertices(), info["template"]["vertices"].get<int>());
  }
}

TEST(CliSolve, TakesLatentAndPriorAndRejectsALatentOfTheWrongLength) {
  const int latent = demea::Model::load(kHand)->latent_size();
  const std::string h = temp("pins.json"), out = temp("solved.obj");
  std::ofstream(h) << R"([{"node": 3, "pin": true}, {"node": 5, "pin": true}])";
  std::string zeros = "0";
  for (int d = 1; d < latent; ++d) zeros += ",0";
  CliRun r = run_cli("solve " + kHand + " --handles " + h + " --latent " + zeros + " --prior 10 --out " + out + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("solve " + kHand + " --handles " + h + " --latent 0,0 --out " + out);
  EXPECT_NE(r.exit_code, 0);
}

TEST(CliSolve, MirrorAddsTheCounterpartHandlesAndRefusesAutoOnAHand) {
  const auto info = inspect();
  const auto& p = info["graph_positions"][12];
  const std::string h = temp("mirror.json"), out = temp("mirror.obj");
  std::ofstream(h) << nlohmann::json::array({{{"node", 12}, {"target", {p[0].get<double>(), p[1].get<double>() + 0.01,
                                                                       p[2].get<double>()}}}})
                          .dump();
  // A left hand has no mirror plane: auto refuses in one line naming the bundle.
  CliRun r = run_cli("solve " + kHand + " --handles " + h + " --mirror auto --out " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(kHand), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--mirror x"), std::string::npos) << r.err;
  // A named plane always works (on a symmetric character the mirrored drag keeps it symmetric:
  // core_symmetry_test); here its handle is added and the plane's error reported.
  r = run_cli("solve " + kHand + " --handles " + h + " --mirror x --out " + out + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("mirror"));
  EXPECT_EQ(j["mirror"]["mirrored_handles"], 1);
  EXPECT_EQ(j["mirror"]["normal"][0], 1.0);
  EXPECT_GT(j["mirror"]["error"].get<double>(), 0.01);  // reported: the hand is far from symmetric
  EXPECT_TRUE(std::filesystem::exists(out));
  r = run_cli("solve " + kHand + " --handles " + h + " --mirror w --out " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("auto, x, y or z"), std::string::npos) << r.err;
}

TEST(CliSolve, BadHandleFilesExitNonZeroWithOneLineNamingTheFile) {
  const std::string out = temp("bad.obj");
  auto expect_one_line_naming = [&](const std::string& args, const std::string& name) {
    const CliRun r = run_cli(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  };
  const std::string missing = temp("missing.json");
  expect_one_line_naming("solve " + kHand + " --handles " + missing + " --out " + out, missing);
  const std::string malformed = temp("malformed.json");
  std::ofstream(malformed) << "[{\"node\": 3, \"target\": [0, 0,";
  expect_one_line_naming("solve " + kHand + " --handles " + malformed + " --out " + out, malformed);
  const std::string out_of_range = temp("range.json");
  std::ofstream(out_of_range) << R"([{"node": 100000, "target": [0, 0, 0]}])";
  expect_one_line_naming("solve " + kHand + " --handles " + out_of_range + " --out " + out, out_of_range);
}

TEST(CliSolve, MissingBundleUnknownSolverAndMissingOptionsFail) {
  const std::string out = temp("bad.obj");
  auto expect_one_line_naming = [&](const std::string& args, const std::string& name) {
    const CliRun r = run_cli(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  };
  const std::string no_bundle = temp("missing.demea");
  std::ofstream(temp("ok.json")) << R"([{"node": 1, "pin": true}])";
  expect_one_line_naming("solve " + no_bundle + " --handles " + temp("ok.json") + " --out " + out, no_bundle);
  expect_one_line_naming("solve " + kHand + " --handles " + temp("ok.json") + " --solver fast --out " + out, "fast");
  EXPECT_NE(run_cli("solve " + kHand + " --out " + out).exit_code, 0);
}

}  // namespace
