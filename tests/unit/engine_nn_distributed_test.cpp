// Data-parallel training on loopback: real processes (this test program started again as a
// worker, see main), PyTorch's c10d TCPStore and ProcessGroupGloo between them.
#include <gtest/gtest.h>

#include <ATen/ATen.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <torch/cuda.h>
#include <torch/utils.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "demea/core/error.hpp"
#include "demea/nn/model.hpp"
#include "demea/nn/training.hpp"
#include "nn/distributed.hpp"
#include "nn/training_steps.hpp"
#include "small_training.hpp"

extern char** environ;

namespace {

using namespace demea;
using namespace demea::testing;
namespace fs = std::filesystem;

// A port nobody listens on now (the kernel's choice for port 0).
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address);
  socklen_t length = sizeof address;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  ::close(fd);
  return ntohs(address.sin_port);
}

DistributedOptions two_ranks(int rank, int port) {
  DistributedOptions d;
  d.world_size = 2;
  d.rank = rank;
  d.master_port = port;
  d.timeout_s = 30;
  return d;
}

// FNV-1a over the bytes of every parameter: equal only when the weights are bit for bit equal.
uint64_t parameter_hash(torch::nn::Module& module) {
  uint64_t h = 1469598103934665603ULL;
  for (const auto& p : module.parameters()) {
    auto t = p.detach().contiguous();
    const auto* bytes = static_cast<const unsigned char*>(t.data_ptr());
    for (size_t i = 0; i < static_cast<size_t>(t.nbytes()); ++i) h = (h ^ bytes[i]) * 1099511628211ULL;
  }
  return h;
}

// Worker "steps": 6 optimisation steps on this rank's part of each batch; writes the hash of the
// weights after every step. Each rank starts from a different random initialisation, so equal
// hashes also show that rank 0's weights were broadcast.
int steps_worker(int rank, int port, const std::string& out) {
  nn::Communicator communicator(two_ranks(rank, port));
  torch::manual_seed(static_cast<uint64_t>(100 + rank));
  nn::Autoencoder network(small_template(), small_config("demea"), small_template().mesh.V, 0.5);
  nn::broadcast_module(communicator, *network);
  nn::AdamState adam(*network);
  nn::GradientAverager averager(communicator, *network, 4096);  // small buckets: several per step
  std::ofstream hashes(out + "." + std::to_string(rank));
  hashes << "buckets " << averager.buckets() << "\n";
  for (int step = 0; step < 6; ++step) {
    std::vector<at::Tensor> rows;
    for (int k = 0; k < 3; ++k) rows.push_back(nn::to_tensor(shape((step + 3 * rank + k) % 6)));
    const double loss = nn::training_step(network, adam, nn::AdamSettings{1e-3}, at::stack(rows), nullptr,
                                          &averager, 0.5);
    hashes << parameter_hash(*network) << " loss " << loss << "\n";
  }
  return 0;
}

// Worker "train": train_model as rank `rank` of 2, batch 4 per rank.
int train_worker(int rank, int port, const std::string& data, const std::string& out, int epochs, bool resume) {
  TrainOptions options;
  options.network = small_config("demea");
  options.learning_rate = 1e-3;
  options.epochs = epochs;
  options.batch_size = 4;
  options.resume = resume;
  options.distributed = two_ranks(rank, port);
  train_model(data, small_template(), out, options);
  return 0;
}

struct Worker {
  pid_t pid = -1;
  std::string err_path;
  int wait_for_exit() const {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  std::string err() const {
    std::ifstream f(err_path);
    return std::string((std::istreambuf_iterator<char>(f)), {});
  }
};

Worker start_worker(const std::vector<std::string>& arguments, const std::string& err_path) {
  std::vector<std::string> all = {"/proc/self/exe", "--distributed-worker"};
  all.insert(all.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  Worker w;
  w.err_path = err_path;
  EXPECT_EQ(posix_spawn(&w.pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  return w;
}

// Both ranks of a two-process run of the worker `mode` with `arguments` after the rank and port;
// true when both exit with 0 (otherwise their messages are reported as a failure).
::testing::AssertionResult run_two_ranks(const TempDir& dir, const std::string& mode,
                                         const std::vector<std::string>& arguments) {
  const std::string port = std::to_string(free_port());
  std::vector<Worker> workers;
  for (const char* rank : {"0", "1"}) {
    std::vector<std::string> all = {mode, rank, port};
    all.insert(all.end(), arguments.begin(), arguments.end());
    workers.push_back(start_worker(all, dir / ("r" + std::string(rank) + ".err")));
  }
  bool ok = true;
  std::string messages;
  for (const auto& w : workers) {
    ok = w.wait_for_exit() == 0 && ok;
    messages += w.err();
  }
  return ok ? ::testing::AssertionSuccess() : ::testing::AssertionFailure() << messages;
}

std::vector<std::string> lines(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(f, line);) out.push_back(line);
  return out;
}

TEST(Distributed, TwoRanksHoldIdenticalParametersAfterEveryStep) {
  TempDir dir;
  ASSERT_TRUE(run_two_ranks(dir, "steps", {dir / "hashes"}));
  const auto a = lines(dir / "hashes.0"), b = lines(dir / "hashes.1");
  ASSERT_EQ(a.size(), 7u);
  ASSERT_EQ(b.size(), 7u);
  EXPECT_GT(std::stoi(a[0].substr(8)), 1) << "several buckets, so that sums start during backward";
  for (size_t step = 1; step < a.size(); ++step) {
    // The hashes are equal; the losses differ, since each rank sees its own samples.
    EXPECT_EQ(a[step].substr(0, a[step].find(' ')), b[step].substr(0, b[step].find(' '))) << "step " << step;
    EXPECT_NE(a[step], b[step]);
  }
}

TEST(Distributed, TwoRanksOfBatch4FollowTheLossCurveOfOneRankOfBatch8) {
  TempDir dir;
  const std::string data = write_dataset(dir, 20);  // 15 training samples: steps of 8, then 7 (4 + 3)
  TrainOptions single;
  single.network = small_config("demea");
  single.learning_rate = 1e-3;
  single.epochs = 4;
  single.batch_size = 8;
  train_model(data, small_template(), dir / "one.demea", single);

  ASSERT_TRUE(run_two_ranks(dir, "train", {data, dir / "two.demea", "4"}));
  const auto one = Model::load(dir / "one.demea"), two = Model::load(dir / "two.demea");
  const auto& a = one->info().training_curve;
  const auto& b = two->info().training_curve;
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), 4u);
  // Tolerance: the two runs sum the same per-sample gradients in another order (float32), so
  // they agree to rounding, which grows slowly over the steps; 1e-4 relative is far below the
  // loss's own change from epoch to epoch (here several percent).
  double largest = 0;
  for (size_t e = 0; e < a.size(); ++e) {
    const double la = a[e]["train_loss"].get<double>(), lb = b[e]["train_loss"].get<double>();
    largest = std::max(largest, std::abs(la - lb) / la);
    EXPECT_NEAR(la, lb, 1e-4 * la) << "epoch " << e + 1;
    const double va = a[e]["val_error"].get<double>(), vb = b[e]["val_error"].get<double>();
    EXPECT_NEAR(va, vb, 1e-4 * va) << "epoch " << e + 1;
  }
  std::cout << "largest relative difference of the epoch losses: " << largest << "\n";
  EXPECT_GT(std::abs(a[0]["train_loss"].get<double>() - a[3]["train_loss"].get<double>()),
            1e-2 * a[0]["train_loss"].get<double>());
  EXPECT_EQ(two->info().hyper_parameters["ranks"], 2);
  EXPECT_FALSE(fs::exists(dir / "two.demea.tmp"));
}

TEST(Distributed, ResumeWorksOnAnotherNumberOfRanks) {
  TempDir dir;
  const std::string data = write_dataset(dir, 20);
  TrainOptions options;
  options.network = small_config("demea");
  options.learning_rate = 1e-3;
  options.batch_size = 8;
  options.epochs = 4;
  train_model(data, small_template(), dir / "full.demea", options);
  options.epochs = 2;
  train_model(data, small_template(), dir / "part.demea", options);
  // Epochs 3 and 4 on two ranks of batch 4, resumed from the one-rank checkpoint.
  ASSERT_TRUE(run_two_ranks(dir, "train", {data, dir / "part.demea", "4", "resume"}));
  const auto full = Model::load(dir / "full.demea"), part = Model::load(dir / "part.demea");
  const auto& a = full->info().training_curve;
  const auto& b = part->info().training_curve;
  ASSERT_EQ(b.size(), 4u);
  for (size_t e = 0; e < 4; ++e)
    EXPECT_NEAR(a[e]["train_loss"].get<double>(), b[e]["train_loss"].get<double>(),
                1e-4 * a[e]["train_loss"].get<double>())
        << "epoch " << e + 1;
}

TEST(Distributed, KillingOneRankEndsTheOtherWithAnError) {
  TempDir dir;
  const std::string data = write_dataset(dir, 20);
  const std::string port = std::to_string(free_port());
  const Worker r0 = start_worker({"train", "0", port, data, dir / "m.demea", "100000"}, dir / "r0.err");
  const Worker r1 = start_worker({"train", "1", port, data, dir / "m.demea", "100000"}, dir / "r1.err");
  // Wait until training runs (rank 0 has written its first epoch), then kill rank 1.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(loss_curve_path(dir / "m.demea")) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(fs::exists(loss_curve_path(dir / "m.demea"))) << r0.err() << r1.err();
  ::kill(r1.pid, SIGKILL);
  const auto killed = std::chrono::steady_clock::now();
  EXPECT_EQ(r1.wait_for_exit(), 128 + SIGKILL);
  EXPECT_EQ(r0.wait_for_exit(), 1);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  std::cout << "rank 0 stopped " << seconds << " s after rank 1 was killed: " << r0.err();
  EXPECT_LT(seconds, 30.0);  // the collectives' timeout (two_ranks); a reset peer ends it at once
  EXPECT_NE(r0.err().find("rank 0 of 2"), std::string::npos) << r0.err();
  EXPECT_NE(r0.err().find("another rank stopped"), std::string::npos) << r0.err();
  // The last bundle rank 0 wrote is whole.
  EXPECT_NO_THROW(Model::load(dir / "m.demea"));
}

TEST(Distributed, ARankWithoutPeersGivesUpAfterTheTimeout) {
  TempDir dir;
  const std::string data = write_dataset(dir);
  TrainOptions options;
  options.network = small_config("demea");
  options.epochs = 1;
  options.distributed = two_ranks(1, free_port());  // rank 1; rank 0 never starts
  options.distributed.timeout_s = 2;
  const auto start = std::chrono::steady_clock::now();
  try {
    train_model(data, small_template(), dir / "m.demea", options);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rendezvous"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 20.0);
  EXPECT_FALSE(fs::exists(dir / "m.demea"));
}

TEST(Distributed, OptionsAreCheckedAndReadFromTheEnvironment) {
  DistributedOptions bad;
  bad.world_size = 2;
  bad.rank = 2;
  EXPECT_THROW(bad.validate(), Error);
  ::setenv("WORLD_SIZE", "4", 1);
  ::setenv("RANK", "3", 1);
  ::setenv("MASTER_ADDR", "10.0.0.7", 1);
  ::setenv("MASTER_PORT", "29555", 1);
  const auto env = DistributedOptions::from_environment();
  EXPECT_EQ(env.world_size, 4);
  EXPECT_EQ(env.rank, 3);
  EXPECT_EQ(env.master_addr, "10.0.0.7");
  EXPECT_EQ(env.master_port, 29555);
  ::setenv("RANK", "three", 1);
  EXPECT_THROW(DistributedOptions::from_environment(), Error);
  for (const char* v : {"WORLD_SIZE", "RANK", "MASTER_ADDR", "MASTER_PORT"}) ::unsetenv(v);
}

TEST(Device, CudaFailsAtStartOnACpuOnlyBuild) {
  EXPECT_NO_THROW(check_device("cpu"));
  EXPECT_THROW(check_device("tpu"), Error);
  if (!torch::cuda::is_available()) {
    try {
      check_device("cuda");
      FAIL() << "expected an error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("CUDA"), std::string::npos) << e.what();
    }
  }
}

}  // namespace

// The tests start this program again with --distributed-worker to get real processes.
int main(int argc, char** argv) {
  if (argc >= 6 && std::string(argv[1]) == "--distributed-worker") {
    at::set_num_threads(1);
    try {
      const std::string mode = argv[2];
      const int rank = std::stoi(argv[3]), port = std::stoi(argv[4]);
      if (mode == "steps") return steps_worker(rank, port, argv[5]);
      if (mode == "train" && argc >= 8)
        return train_worker(rank, port, argv[5], argv[6], std::stoi(argv[7]), argc >= 9 && std::string(argv[8]) == "resume");
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
    return 2;
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
