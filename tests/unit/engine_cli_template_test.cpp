// The `demea template` command line contract: JSON keys, exit codes, one-line errors.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "demea/io/mesh_io.hpp"
#include "demea/template/template.hpp"
#include "cli_run.hpp"
#include "test_meshes.hpp"

namespace {

using demea::testing::CliRun;
using demea::testing::run_cli;

std::string temp(const std::string& name) { return demea::testing::temp_path(name); }

TEST(CliTemplate, VersionPrints) {
  const CliRun r = run_cli("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find(DEMEA_VERSION), std::string::npos);
}

TEST(CliTemplate, JsonSummaryHasTheContractKeysAndWritesAReadableTemplate) {
  const std::string mesh = temp("sphere.obj"), out = temp("sphere.demea-template");
  demea::save_mesh(mesh, demea::testing::lumpy_sphere(3));
  const CliRun r = run_cli("template " + mesh + " --json --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"vertices", "levels", "graph_level", "graph_nodes", "graph_edges", "spiral_lengths", "seconds"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["vertices"], 642);
  EXPECT_EQ(j["levels"].size(), 5u);
  EXPECT_EQ(j["levels"][0], 642);
  const demea::MeshTemplate t = demea::load_template(out);
  EXPECT_EQ(t.graph.num_nodes(), j["graph_nodes"].get<int>());
  EXPECT_EQ(t.level_sizes(), j["levels"].get<std::vector<int>>());
}

TEST(CliTemplate, BadInputExitsNonZeroWithOneLineNamingTheFile) {
  const std::string missing = temp("does-not-exist.obj");
  CliRun r = run_cli("template " + missing);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;

  const std::string garbage = temp("garbage.obj");
  std::ofstream(garbage) << "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  r = run_cli("template " + garbage);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(garbage), std::string::npos) << r.err;

  r = run_cli("template");
  EXPECT_NE(r.exit_code, 0);
  r = run_cli("template " + garbage + " --no-such-option");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--no-such-option"), std::string::npos);
}

}  // namespace
