#pragma once
// TensorBlockCache: the c10::Allocator behind demea::cache_tensor_blocks (demea/nn/tensor_memory.hpp).
// Its own instances serve the tests; the process-wide one is installed with c10::SetCPUAllocator.
#include <c10/core/Allocator.h>

#include <cstddef>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "demea/nn/tensor_memory.hpp"

namespace demea::nn {

class TensorBlockCache final : public c10::Allocator {
 public:
  explicit TensorBlockCache(std::size_t max_cached_bytes) : max_cached_bytes_(max_cached_bytes) {}
  // Unmaps the free blocks; blocks still in use must not outlive it (the process-wide one is never
  // destroyed).
  ~TensorBlockCache() override;

  c10::DataPtr allocate(std::size_t bytes) const override;
  TensorBlockStats stats() const;

 private:
  struct Header;  // at the start of every block: its size and its cache
  static void release(void* block);
  void give_back(void* block, std::size_t size) const;

  std::size_t max_cached_bytes_;
  mutable std::mutex mutex_;
  mutable std::unordered_map<std::size_t, std::vector<void*>> free_;  // by block size
  mutable TensorBlockStats stats_;
};

}  // namespace demea::nn
