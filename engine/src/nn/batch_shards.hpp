#pragma once
// Data parallelism inside one process: a batch split into contiguous shards, each run on a thread
// of its own with an even part of the compute threads. Measured reason: at two threads LibTorch's
// and oneDNN's own splitting of each op gave the DEMEA training step 1.08-1.24x and the decoder
// 0.94x of one thread (bench_nn, a 2-core machine): the ops are too small to split and libgomp's
// idle workers spin between them. Shards join twice a step (after backward, after Adam): 1.80x.
#include <ATen/ATen.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace demea::nn {

struct BatchShard {
  int64_t first = 0, size = 0;  // samples [first, first + size) of the batch
  int threads = 1;              // OpenMP threads of the shard's own ops
};

// `samples` split over `threads`: at most one shard per sample, sizes differing by at most one,
// each shard with threads / shards OpenMP threads (the first ones take the remainder). One shard
// holding everything for threads <= 1 or a single sample.
std::vector<BatchShard> split_batch(int64_t samples, int threads);

// Item indices in `groups` groups of about equal total weight (largest first, each to the
// lightest group so far); a group may be empty.
std::vector<std::vector<size_t>> split_by_weight(const std::vector<int64_t>& weights, size_t groups);

// Runs work(k) for every shard: shard 0 on the calling thread, the others on threads started for
// the call, each with its shard's OpenMP thread count and the caller's LibTorch thread-local state
// (grad mode, inference mode). Returns when all have ended; rethrows the first shard's exception.
void run_shards(const std::vector<BatchShard>& shards, const std::function<void(size_t)>& work);

// f applied to the shards of `batch` (dimension 0) over the calling thread's compute threads
// and the results joined along dimension 0; f itself on a batch outside the CPU.
at::Tensor map_shards(const at::Tensor& batch, const std::function<at::Tensor(const at::Tensor&)>& f);

}  // namespace demea::nn
