#include "nn/tensor_block_cache.hpp"

#include <c10/core/CPUAllocator.h>
#include <sys/mman.h>

#include <new>

namespace demea {

namespace {
constexpr std::size_t kPage = 4096;
// c10 aligns CPU tensors to 64 bytes; the header takes the first 64 of a page-aligned block.
constexpr std::size_t kHeaderBytes = 64;
}  // namespace

std::size_t tensor_block_size(std::size_t bytes) {
  const std::size_t total = bytes + kHeaderBytes;
  const int octave = 63 - __builtin_clzll(total);  // 2^octave <= total < 2^(octave + 1)
  std::size_t step = (std::size_t{1} << octave) / 4;
  if (step < kPage) step = kPage;
  return (total + step - 1) / step * step;
}

namespace nn {

struct TensorBlockCache::Header {
  std::size_t size;
  const TensorBlockCache* cache;
};
TensorBlockCache::~TensorBlockCache() {
  for (auto& [size, blocks] : free_)
    for (void* block : blocks) munmap(block, size);
}

c10::DataPtr TensorBlockCache::allocate(std::size_t bytes) const {
  static_assert(sizeof(Header) <= kHeaderBytes);
  if (bytes < kTensorBlockMinBytes) return c10::GetDefaultCPUAllocator()->allocate(bytes);
  const std::size_t size = tensor_block_size(bytes);
  void* block = nullptr;
  {
    const std::lock_guard lock(mutex_);
    if (auto it = free_.find(size); it != free_.end() && !it->second.empty()) {
      block = it->second.back();
      it->second.pop_back();
      stats_.cached_bytes -= size;
      ++stats_.reused;
    }
  }
  if (!block) {
    block = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (block == MAP_FAILED) throw std::bad_alloc();
    const std::lock_guard lock(mutex_);
    stats_.mapped_bytes += size;
    ++stats_.mapped;
  }
  *static_cast<Header*>(block) = Header{size, this};
  return {static_cast<char*>(block) + kHeaderBytes, block, &TensorBlockCache::release, c10::Device(c10::DeviceType::CPU)};
}

void TensorBlockCache::release(void* block) {
  const Header header = *static_cast<const Header*>(block);
  header.cache->give_back(block, header.size);
}

void TensorBlockCache::give_back(void* block, std::size_t size) const {
  {
    const std::lock_guard lock(mutex_);
    if (stats_.cached_bytes + size <= max_cached_bytes_) {
      free_[size].push_back(block);
      stats_.cached_bytes += size;
      return;
    }
    stats_.mapped_bytes -= size;
    ++stats_.unmapped;
  }
  munmap(block, size);
}

TensorBlockStats TensorBlockCache::stats() const {
  const std::lock_guard lock(mutex_);
  return stats_;
}

namespace {
TensorBlockCache* process_cache = nullptr;  // never destroyed: tensors may be freed at exit
}  // namespace

}  // namespace nn

void cache_tensor_blocks(std::size_t max_cached_bytes) {
  if (nn::process_cache) return;
  nn::process_cache = new nn::TensorBlockCache(max_cached_bytes);
  // Priority above the default allocator's registration, which would otherwise win.
  c10::SetCPUAllocator(nn::process_cache, /*priority=*/1);
}

TensorBlockStats tensor_block_stats() { return nn::process_cache ? nn::process_cache->stats() : TensorBlockStats{}; }

}  // namespace demea
