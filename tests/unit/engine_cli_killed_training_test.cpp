// Kills at the worst moment (issue 17), the bundle and checkpoint writers in real use: `demea train`
// writes OUT.ckpt and then OUT after every epoch; it is SIGKILLed repeatedly, every other time at a
// random moment and otherwise as soon as one of those writes has begun, and after every kill both files are whole bundles (Model::load), nothing visible is left beside
// them (only hidden ".<name>.tmp-<pid>" temporaries, which the next write removes), and --resume
// continues from the checkpoint.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <thread>

#include "cli_run.hpp"
#include "kill_loop.hpp"
#include "demea/nn/model.hpp"
#include "demea/io/tensor_file.hpp"
#include "demea/nn/training.hpp"

namespace {

namespace fs = std::filesystem;
using demea::testing::run_cli;
using demea::testing::temp_path;

TEST(CliKilledTraining, BundleAndCheckpointStayWholeThroughRandomKills) {
  const fs::path dir = temp_path("killed_training");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string data = (dir / "hand").string(), out = (dir / "hand.demea").string();
  ASSERT_EQ(run_cli("data hand --count 40 --seed 3 --out " + data).exit_code, 0);
  const std::string template_path = (dir / "hand.demea-template").string();
  ASSERT_EQ(run_cli("template " + data + "/template.ply --out " + template_path).exit_code, 0);
  const std::string ckpt = demea::checkpoint_path(out);
  const auto start_training = [&] {
    const pid_t child = ::fork();
    if (child == 0) {
      execl(DEMEA_CLI_PATH, DEMEA_CLI_PATH, "train", "--data", data.c_str(), "--template", template_path.c_str(),
            "--model", "demea", "--latent", "8", "--epochs", "400", "--threads", "1", "--max-samples", "8",
            "--seed", "1", "--out", out.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    return child;
  };
  // How long the first bundle takes on this machine (LibTorch's start, the first epoch).
  const auto started = std::chrono::steady_clock::now();
  pid_t first = start_training();
  ASSERT_GE(first, 0);
  while (!fs::exists(out) && std::chrono::steady_clock::now() - started < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const double first_bundle = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ::kill(first, SIGKILL);
  ::waitpid(first, nullptr, 0);
  ASSERT_TRUE(fs::exists(out)) << "no bundle within 120 s";

  std::mt19937 rng(17);
  // From just before the first epoch's writes to a few epochs later: most kills land amid epochs.
  std::uniform_real_distribution<double> moment(0.8 * first_bundle, 1.2 * first_bundle + 3.0);
  int kills = 0, mid_write = 0;
  for (int round = 0; round < 8; ++round) {
    const pid_t child = start_training();
    ASSERT_GE(child, 0);
    if (round % 2 == 0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(moment(rng)));
    } else {  // the worst moment: as soon as a checkpoint or bundle write has begun
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
      while (demea::testing::temporaries_in(dir) == 0 && std::chrono::steady_clock::now() < give_up)
        std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "demea train ended by itself before the kill (status " << status << ")";
    kills += 1;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (name.find(".tmp-") != std::string::npos) {
        mid_write += 1;
        EXPECT_EQ(name[0], '.') << "a visible temporary: " << name;
      } else {
        EXPECT_TRUE(name == "hand" || name == "hand.demea-template" || name == "hand.demea" || name == "hand.demea.ckpt" ||
                    name == "hand.loss.csv")
            << "round " << round << " left " << name;
      }
    }
    for (const std::string& file : {out, ckpt}) {
      if (!fs::exists(file)) continue;  // killed before the first epoch ended
      EXPECT_NO_THROW(demea::Model::load(file)) << "round " << round << ": " << file << " is not a whole bundle";
    }
  }
  std::printf("[ killed    ] demea train: %d kills, %d with a write in flight; first bundle after %.1f s\n", kills,
              mid_write, first_bundle);
  EXPECT_GE(mid_write, 2) << "no kill landed inside a checkpoint or bundle write";

  // One more epoch from the checkpoint: it writes the checkpoint and the bundle again.
  ASSERT_TRUE(fs::exists(ckpt));
  const int done = demea::TensorFile::load(ckpt).metadata["checkpoint"]["epoch"].get<int>();
  const auto resumed = run_cli("train --data " + data + " --template " + template_path + " --model demea --latent 8 "
                               "--threads 1 --max-samples 8 --seed 1 --resume --epochs " + std::to_string(done + 1) +
                               " --out " + out);
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(demea::TensorFile::load(ckpt).metadata["checkpoint"]["epoch"].get<int>(), done + 1);
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << "left after the next write: " << entry.path();
  fs::remove_all(dir);
}

}  // namespace
