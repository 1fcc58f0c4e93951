// A batch split over threads (nn/batch_shards.hpp): how it splits, what the threads inherit, and
// that the sharded training step and reconstruction are the whole batch's, to rounding.
#include <gtest/gtest.h>

#include <ATen/ATen.h>
#include <omp.h>
#include <torch/utils.h>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <stdexcept>
#include <thread>

#include "demea/nn/training.hpp"
#include "nn/batch_shards.hpp"
#include "nn/training_steps.hpp"
#include "small_training.hpp"

namespace {

using namespace demea;
using namespace demea::testing;

struct ThreadCount {  // restores the compute threads of the test's process
  int before = compute_threads();
  ~ThreadCount() { set_compute_threads(before); }
};

at::Tensor batch_of(int first, int count) {
  std::vector<at::Tensor> rows;
  for (int k = first; k < first + count; ++k) rows.push_back(nn::to_tensor(shape(k % 6)));
  return at::stack(rows);
}

nn::Autoencoder make_network() {
  torch::manual_seed(5);
  return nn::Autoencoder(small_template(), small_config("demea"), small_template().mesh.V, 0.5);
}

double largest_parameter_difference(nn::Autoencoder& a, nn::Autoencoder& b) {
  double largest = 0;
  const auto pa = a->parameters(), pb = b->parameters();
  for (size_t i = 0; i < pa.size(); ++i)
    largest = std::max(largest, (pa[i] - pb[i]).abs().max().item<double>());
  return largest;
}

}  // namespace

TEST(BatchShards, SplitEvenlyWithTheThreadsShared) {
  const auto five = nn::split_batch(5, 2);
  ASSERT_EQ(five.size(), 2u);
  EXPECT_EQ(five[0].first, 0);
  EXPECT_EQ(five[0].size, 2);
  EXPECT_EQ(five[1].first, 2);
  EXPECT_EQ(five[1].size, 3);
  EXPECT_EQ(five[0].threads, 1);
  const auto few = nn::split_batch(3, 8);  // one shard a sample, the threads shared out
  ASSERT_EQ(few.size(), 3u);
  EXPECT_EQ(few[0].threads + few[1].threads + few[2].threads, 8);
  EXPECT_EQ(few[2].threads, 2);
  for (const auto& [samples, threads] : {std::pair{1, 2}, std::pair{6, 1}, std::pair{6, 0}}) {
    const auto one = nn::split_batch(samples, threads);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_EQ(one[0].size, samples);
    EXPECT_EQ(one[0].threads, std::max(1, threads));
  }
}

TEST(BatchShards, ThreadsInheritGradModeAndTheirOpenMpCount) {
  const auto shards = nn::split_batch(4, 2);
  std::vector<int> grad_enabled(2, -1), openmp(2, -1);
  std::vector<std::thread::id> ids(2);
  {
    at::NoGradGuard no_grad;
    nn::run_shards(shards, [&](size_t k) {
      grad_enabled[k] = at::GradMode::is_enabled();
      openmp[k] = omp_get_max_threads();
      ids[k] = std::this_thread::get_id();
    });
  }
  EXPECT_EQ(grad_enabled, (std::vector<int>{0, 0}));
  EXPECT_EQ(openmp, (std::vector<int>{1, 1}));
  EXPECT_EQ(ids[0], std::this_thread::get_id());
  EXPECT_NE(ids[1], ids[0]);
}

TEST(BatchShards, AShardsExceptionReachesTheCaller) {
  std::atomic<int> ran{0};
  EXPECT_THROW(nn::run_shards(nn::split_batch(3, 3),
                              [&](size_t k) {
                                ++ran;
                                if (k == 2) throw std::runtime_error("shard 2 failed");
                              }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 3);  // the others ran to their end
}

// The shard threads of the parent are not in a forked child: it must start its own, not wait for them.
TEST(BatchShards, AForkedChildRunsItsShardsOnThreadsOfItsOwn) {
  nn::run_shards(nn::split_batch(2, 2), [](size_t) {});  // the parent's threads exist
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::atomic<int> ran{0};
    nn::run_shards(nn::split_batch(2, 2), [&](size_t) { ++ran; });
    ::_exit(ran == 2 ? 0 : 1);
  }
  int status = 0;
  for (int waited_ms = 0; ::waitpid(child, &status, WNOHANG) == 0; waited_ms += 10) {
    if (waited_ms > 30000) {
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
      FAIL() << "the child hung in run_shards";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

// Two shards of an uneven batch of 5 against one: same losses, same weights after Adam's steps.
TEST(BatchShards, ShardedTrainingStepsAreTheWholeBatchs) {
  ThreadCount restore;
  auto whole = make_network(), sharded = make_network();
  nn::AdamState whole_adam(*whole), sharded_adam(*sharded);
  const nn::AdamSettings settings{1e-3, 0.9, 0.999, 1e-8};
  for (int step = 0; step < 4; ++step) {
    const auto batch = batch_of(step, 5);
    set_compute_threads(1);
    nn::LatentAccumulator whole_codes(4), sharded_codes(4);
    const double expected = nn::training_step(whole, whole_adam, settings, batch, &whole_codes);
    set_compute_threads(2);
    const double loss = nn::training_step(sharded, sharded_adam, settings, batch, &sharded_codes);
    EXPECT_NEAR(loss, expected, 1e-6 * expected) << "step " << step;
    for (size_t d = 0; d < 4; ++d)
      EXPECT_NEAR(sharded_codes.stats().mean[d], whole_codes.stats().mean[d], 1e-5) << "step " << step;
  }
  // Adam divides by the root of its second moment, so rounding in the gradients shows most in
  // parameters whose gradients are near zero; 4 steps at 1e-3 move a weight by at most 4e-3.
  EXPECT_LT(largest_parameter_difference(whole, sharded), 1e-4);
  auto start = make_network();
  EXPECT_GT(largest_parameter_difference(whole, start), 1e-3);  // the steps did move them
}

TEST(BatchShards, ShardedReconstructionIsTheWholeBatchs) {
  ThreadCount restore;
  auto network = make_network();
  const auto batch = batch_of(0, 5);
  set_compute_threads(1);
  const auto expected = nn::reconstruct(network, batch);
  set_compute_threads(2);
  const auto sharded = nn::reconstruct(network, batch);
  ASSERT_EQ(sharded.sizes(), expected.sizes());
  EXPECT_TRUE(at::allclose(sharded, expected, 1e-5, 1e-6));
}
