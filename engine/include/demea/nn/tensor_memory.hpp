#pragma once
// Where the process's LibTorch CPU tensors get their memory (no torch types here: Studio calls
// this from main; the CLI keeps malloc with keep_large_allocations).
#include <cstddef>

namespace demea {

// Serves every CPU tensor of at least kTensorBlockMinBytes from blocks of a few fixed sizes (four
// per power of two, so at most a quarter is wasted), mapped straight from the kernel and kept after
// the tensor is freed for the next tensor of the same size class. A solve, a training step and a
// decoded frame ask for the same sizes again and again; served from malloc, their varying mix left
// holes in the worker threads' heaps that a long Studio session kept growing (issue 17's soak). At
// most `max_cached_bytes` of free blocks are kept; a block freed beyond that goes back to the
// kernel. Smaller tensors stay with LibTorch's own allocator. Call once, first thing in main.
void cache_tensor_blocks(std::size_t max_cached_bytes = std::size_t{1} << 30);

inline constexpr std::size_t kTensorBlockMinBytes = std::size_t{64} << 10;

struct TensorBlockStats {
  std::size_t mapped_bytes = 0;  // every block mapped now, in use or free
  std::size_t cached_bytes = 0;  // the free ones among them
  std::size_t reused = 0;        // allocations served by a freed block
  std::size_t mapped = 0;        // allocations that mapped a new block
  std::size_t unmapped = 0;      // freed blocks given back because the cache was full
};
// The process-wide cache's figures (all zero before cache_tensor_blocks).
TensorBlockStats tensor_block_stats();

// The size of the block that serves a tensor of `bytes` (bytes >= kTensorBlockMinBytes), header
// included: at least bytes + 64, a multiple of the page size, at most a quarter above it.
std::size_t tensor_block_size(std::size_t bytes);

}  // namespace demea
