// `demea character`: a rigged asset nobody here made (Debian's assimp-testmodels) to a bundle, a
// resume after SIGKILL, and the one-line error for an asset without a rig.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_run.hpp"
#include "demea/data/dataset.hpp"
#include "demea/nn/model.hpp"
#include "demea/data/skinned_asset.hpp"
#include "demea/template/template.hpp"
#include "demea/nn/training.hpp"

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
  // 100 clip frames are too few to replay alone: they join poses of the correlated space.
  EXPECT_EQ(j["poses"]["pose_space"], "correlated") << j["poses"].dump();
  EXPECT_EQ(j["poses"]["pose_space_requested"], "automatic");
  EXPECT_GT(j["poses"]["clip_frames"].get<int>(), 0);
  EXPECT_TRUE(j["latent"]["chosen"].get<bool>());
  const int latent = j["latent"]["size"].get<int>();
  EXPECT_TRUE(latent == 8 || latent == 16 || latent == 32 || latent == 64) << latent;
  EXPECT_GE(j["latent"]["explained"].get<double>(), j["latent"]["components"].get<int>() <= 64 ? 0.99 : 0.0);
  const auto model = demea::Model::load(out);
  EXPECT_EQ(model->latent_size(), latent);
  EXPECT_EQ(model->info().up, (demea::UpDirection{1, 1}));  // Y-up, detected: .X files state nothing
  EXPECT_EQ(model->info().up_origin, "detected from the rest pose");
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

TEST(CliCharacter, WithoutEpochsTrainingEndsWithTheBudget) {
  const std::string out = temp_path("budget.demea");
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_cli(std::string("character ") + kRiggedAsset + " --out " + out +
                         " --poses 60 --minutes 0.05 --patience 0 --threads 1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // Without the 3 s budget the cap of 10000 epochs would run for many minutes.
  EXPECT_GE(j["epochs_run"].get<int>(), 1);
  EXPECT_LT(j["epochs_run"].get<int>(), 1000);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(120));
  EXPECT_TRUE(fs::exists(out));
  fs::remove_all(out + ".work");
}

// --baseline trains CA on the same split and latent, and reports its figures beside the model's.
TEST(CliCharacter, BaselineTrainsCaOnTheSameSplit) {
  const std::string out = temp_path("baseline.demea");
  const auto r = run_cli(std::string("character ") + kRiggedAsset + " --out " + out +
                         " --poses 60 --epochs 1 --latent 8 --threads 1 --baseline --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["baseline"].is_object()) << r.out;
  EXPECT_EQ(j["baseline"]["model"], "ca");
  EXPECT_EQ(j["baseline"]["epochs_run"], 1);
  EXPECT_EQ(j["baseline"]["test_errors"]["samples"], j["test_errors"]["samples"]);
  EXPECT_GT(j["baseline"]["test_errors"]["mean"].get<double>(), 0.0);
  EXPECT_GT(j["baseline"]["test_errors"]["artifacts"]["edge_change_p99"].get<double>(), 0.0);
  const auto ca = demea::Model::load(j["baseline"]["bundle"].get<std::string>());
  EXPECT_EQ(ca->info().model, "ca");
  EXPECT_EQ(ca->latent_size(), 8);
  EXPECT_EQ(demea::Model::load(out)->info().model, "demea");

  const auto text = run_cli(std::string("character ") + kRiggedAsset + " --out " + out +
                            " --poses 60 --epochs 2 --latent 8 --threads 1 --resume");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_EQ(text.out.find("baseline   CA"), std::string::npos) << "no baseline line without --baseline";
  fs::remove_all(out + ".work");
}

TEST(CliCharacter, PoseSpacesAreChosenByNameAndRecorded) {
  const auto unknown = run_cli(std::string("character ") + kRiggedAsset + " --out " + temp_path("x.demea") +
                               " --pose-space gaussian");
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_NE(unknown.err.find("unknown pose space 'gaussian' (choose clips, random, limits, correlated or symmetric)"),
            std::string::npos)
      << unknown.err;
  // BCN_Epileptic.X has no joint limits, and names its sides _Left/_Right.
  const std::string dir = temp_path("bcn-poses");
  const auto limits = run_cli(std::string("data pose ") + kRiggedAsset + " --count 20 --out " + dir + " --pose-space limits");
  ASSERT_EQ(limits.exit_code, 0) << limits.err;
  auto provenance = demea::Dataset::open(dir).meta().provenance;
  EXPECT_EQ(provenance["pose_space"], "limits");
  EXPECT_EQ(provenance["pose_space_summary"]["joints_with_limits"], 0);
  EXPECT_NE(provenance["pose_space_summary"]["fallback"].get<std::string>().find("have no limits"), std::string::npos);
  const auto symmetric = run_cli(std::string("data pose ") + kRiggedAsset + " --count 20 --out " + dir + " --pose-space symmetric");
  ASSERT_EQ(symmetric.exit_code, 0) << symmetric.err;
  provenance = demea::Dataset::open(dir).meta().provenance;
  EXPECT_GE(provenance["pose_space_summary"]["pairs"].get<int>(), 10) << provenance.dump();
  const auto clips = run_cli(std::string("data pose ") + kRiggedAsset + " --count 500 --out " + dir + " --pose-space clips");
  ASSERT_EQ(clips.exit_code, 0) << clips.err;
  provenance = demea::Dataset::open(dir).meta().provenance;
  const size_t frames = demea::load_skinned_asset(kRiggedAsset).clips.at(0).frames.size();
  EXPECT_EQ(provenance["samples"], frames);  // every frame of the dance, no more
  EXPECT_EQ(demea::Dataset::open(dir).test().samples(), std::llround(0.1 * double(frames)));
  const auto none = run_cli(std::string("data pose ") + kRiggedAsset + " --count 20 --out " + dir + " --pose-space clips --no-clips");
  EXPECT_NE(none.exit_code, 0);
  fs::remove_all(dir);
}

TEST(CliCharacter, ClipsOfAnotherSkeletonGetOneLineNamingTheFile) {
  const std::string other = "/usr/share/assimp/models/FBX/animation_with_skeleton.fbx";
  const auto r = run_cli(std::string("data pose ") + kRiggedAsset + " --count 20 --out " + temp_path("mismatch") +
                         " --clips " + other);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(other), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("do not match the rig of BCN_Epileptic.X"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(CliCharacter, AnIqmCharacterIsRecordedZUp) {
  const std::string iqm = "/usr/share/assimp/models/IQM/mrfixit.iqm", dir = temp_path("mrfixit-poses");
  const auto r = run_cli("data pose " + iqm + " --count 20 --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto provenance = demea::Dataset::open(dir).meta().provenance;
  EXPECT_EQ(provenance["up_axis"], "+Z");
  EXPECT_EQ(provenance["up_axis_origin"], "IQM convention");
  fs::remove_all(dir);
}

TEST(CliCharacter, AssetWithoutARigGetsOneLineNamingIt) {
  const auto r = run_cli(std::string("character ") + kUnriggedAsset + " --out " + temp_path("human.demea") + " --epochs 1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(kUnriggedAsset), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no skin"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace
