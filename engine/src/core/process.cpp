#include "demea/core/process.hpp"

#include <malloc.h>

namespace demea {

void keep_large_allocations() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

void share_one_heap() { mallopt(M_ARENA_MAX, 1); }

void release_free_memory() { malloc_trim(0); }

}  // namespace demea
