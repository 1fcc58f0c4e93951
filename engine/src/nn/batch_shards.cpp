#include "nn/batch_shards.hpp"

#include <ATen/Parallel.h>
#include <ATen/ThreadLocalState.h>

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <pthread.h>
#include <thread>

#include "core/openmp_threads.hpp"

namespace demea::nn {

namespace {

thread_local bool inside_shard = false;

// Threads kept for the shards beyond the caller's, one call at a time. Measured reason for keeping
// them: ATen initialises a new thread's intra-op count on its first parallel op with
// at::set_num_threads, which sets the thread's OpenMP count to the process-wide one (overriding
// the shard's) and rebuilds LibTorch's pthreadpool; with a thread started per call the 2-thread
// step took 39 ms instead of 13.6 (bench_nn). Each of these threads does that once, at its start.
class ShardThreads {
 public:
  // Never destroyed: its threads wait until the process ends. A forked child has none of them
  // (and maybe a mutex held by a thread it lacks), so it starts a set of its own.
  static ShardThreads& instance() {
    static const bool registered = pthread_atfork(nullptr, nullptr, [] { current() = new ShardThreads; }) == 0;
    (void)registered;
    return *current();
  }

  // Runs task(0) on the calling thread and task(k) for k in [1, count) on the kept threads, and
  // waits for all of them.
  void run(size_t count, const std::function<void(size_t)>& task) {
    std::lock_guard one_call(call_mutex_);
    {
      std::lock_guard lock(mutex_);
      while (threads_.size() + 1 < count) {
        const size_t shard = threads_.size() + 1;
        threads_.emplace_back([this, shard] { serve(shard); });
        threads_.back().detach();
      }
      task_ = &task;
      count_ = count;
      remaining_ = count - 1;
      ++round_;
    }
    wake_.notify_all();
    task(0);
    std::unique_lock lock(mutex_);
    finished_.wait(lock, [&] { return remaining_ == 0; });
    task_ = nullptr;
  }

 private:
  static ShardThreads*& current() {
    static ShardThreads* threads = new ShardThreads;
    return threads;
  }

  void serve(size_t shard) {
    at::internal::lazy_init_num_threads();
    uint64_t seen = 0;
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return round_ != seen; });
      seen = round_;
      if (shard >= count_) continue;
      const auto* task = task_;
      lock.unlock();
      (*task)(shard);
      lock.lock();
      if (--remaining_ == 0) finished_.notify_one();
    }
  }

  std::mutex call_mutex_, mutex_;
  std::condition_variable wake_, finished_;
  std::vector<std::thread> threads_;
  const std::function<void(size_t)>* task_ = nullptr;
  size_t count_ = 0, remaining_ = 0;
  uint64_t round_ = 0;
};

}  // namespace

std::vector<BatchShard> split_batch(int64_t samples, int threads) {
  const int64_t count = std::max<int64_t>(1, std::min<int64_t>(samples, threads));
  std::vector<BatchShard> shards;
  for (int64_t k = 0; k < count; ++k) {
    BatchShard shard;
    shard.first = samples * k / count;
    shard.size = samples * (k + 1) / count - shard.first;
    shard.threads = std::max(1, threads / static_cast<int>(count) + (k < threads % count ? 1 : 0));
    shards.push_back(shard);
  }
  return shards;
}

std::vector<std::vector<size_t>> split_by_weight(const std::vector<int64_t>& weights, size_t groups) {
  std::vector<std::vector<size_t>> out(std::max<size_t>(1, groups));
  std::vector<int64_t> load(out.size(), 0);
  std::vector<size_t> order(weights.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return weights[a] > weights[b]; });
  for (size_t i : order) {
    const auto lightest = static_cast<size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    out[lightest].push_back(i);
    load[lightest] += weights[i];
  }
  return out;
}

void run_shards(const std::vector<BatchShard>& shards, const std::function<void(size_t)>& work) {
  std::vector<std::exception_ptr> failures(shards.size());
  const at::ThreadLocalState caller_state;
  const std::function<void(size_t)> run = [&](size_t k) {
    const bool outer = inside_shard;
    inside_shard = true;  // a shard's own shards run on its thread, one after the other
    try {
      at::ThreadLocalStateGuard state(caller_state);
      OpenMpThreads threads(shards[k].threads);
      work(k);
    } catch (...) {
      failures[k] = std::current_exception();
    }
    inside_shard = outer;
  };
  if (shards.size() > 1 && !inside_shard) {
    ShardThreads::instance().run(shards.size(), run);
  } else {
    for (size_t k = 0; k < shards.size(); ++k) run(k);
  }
  for (const auto& failure : failures)
    if (failure) std::rethrow_exception(failure);
}

at::Tensor map_shards(const at::Tensor& batch, const std::function<at::Tensor(const at::Tensor&)>& f) {
  if (!batch.is_cpu()) return f(batch);
  const auto shards = split_batch(batch.size(0), at::get_num_threads());
  std::vector<at::Tensor> parts(shards.size());
  run_shards(shards, [&](size_t k) { parts[k] = f(batch.narrow(0, shards[k].first, shards[k].size)); });
  if (parts.size() == 1) return parts.front();
  // On one thread: a join split over the caller's OpenMP team leaves that team's worker
  // spin-waiting while the next call's shards run (measured: batch-8 decoding at 2 threads 0.95x
  // of one with the split join).
  OpenMpThreads one_thread(1);
  return at::cat(parts);
}

}  // namespace demea::nn
