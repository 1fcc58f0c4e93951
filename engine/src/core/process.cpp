#include "demea/core/process.hpp"

#include <malloc.h>

namespace demea {

void keep_large_allocations() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

void release_free_memory() { malloc_trim(0); }

}  // namespace demea
