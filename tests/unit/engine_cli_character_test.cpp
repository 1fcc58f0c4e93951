// `demea character`: a rigged asset nobody here made (Debian's assimp-testmodels) to a bundle, a
// resume after SIGKILL, and the one-line error for an asset without a rig.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_run.hpp"
#include "demea/template.hpp"
#include "demea/training.hpp"

namespace {

namespace fs = std::filesystem;
using demea::testing::run_cli;
using demea::testing::temp_path;

const char* kRiggedAsset = "/usr/share/assimp/models/X/BCN_Epileptic.X";  // 2633 vertices, 6 parts
const char* kUnriggedAsset = "/usr/share/assimp/models/BLEND/HUMAN.blend";

TEST(CliCharacter, RiggedAssetBecomesAnEvaluatedBundle) {
  const std::string out = temp_path("bcn.demea");
  const auto r = run_cli(std::string("character ") + kRiggedAsset + " --out " + out + " --poses 60 --epochs 1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(fs::exists(out));
  EXPECT_EQ(j["epochs_run"], 1);
  EXPECT_GT(j["template"]["parts"].get<int>(), 1);
  EXPECT_EQ(j["test_errors"]["samples"], 6);  // 10% of 60 poses
  EXPECT_GT(j["test_errors"]["mean"].get<double>(), 0.0);
  // The bundle's template keeps the posed dataset's vertex order and count.
  EXPECT_EQ(demea::load_template(out).mesh.num_vertices(), j["template"]["vertices"].get<int>());

  const auto again = run_cli(std::string("character ") + kRiggedAsset + " --out " + out + " --poses 60 --epochs 2 --resume --json");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto k = nlohmann::json::parse(again.out);
  EXPECT_TRUE(k["reused_dataset"].get<bool>());
  EXPECT_TRUE(k["reused_template"].get<bool>());
  EXPECT_EQ(k["epochs_run"], 1);  // epoch 2 only
  fs::remove_all(out + ".work");
}

TEST(CliCharacter, ResumesAfterSigkill) {
  const std::string out = temp_path("killed.demea");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    execl(DEMEA_CLI_PATH, DEMEA_CLI_PATH, "character", kRiggedAsset, "--out", out.c_str(), "--poses", "200", "--epochs",
          "40", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it once the first epoch's checkpoint is there (the dataset and template are done then).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(demea::checkpoint_path(out)) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(fs::exists(demea::checkpoint_path(out))) << "no checkpoint within 120 s";

  const auto r = run_cli(std::string("character ") + kRiggedAsset + " --out " + out + " --poses 200 --epochs 2 --resume --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["reused_dataset"].get<bool>());
  EXPECT_LE(j["epochs_run"].get<int>(), 1);  // at most the second epoch was left
  EXPECT_TRUE(fs::exists(out));
  fs::remove_all(out + ".work");
}

TEST(CliCharacter, AssetWithoutARigGetsOneLineNamingIt) {
  const auto r = run_cli(std::string("character ") + kUnriggedAsset + " --out " + temp_path("human.demea") + " --epochs 1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(kUnriggedAsset), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no skin"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace
