#pragma once
// A scope over OpenMP's thread count (LibTorch's, oneDNN's and OpenBLAS's regions all take it).
#include <omp.h>

#include <algorithm>

namespace demea {

// For its scope the calling thread's OpenMP regions run on `count` threads (at least one). The
// count is an ICV of the calling thread alone (libgomp), so other threads keep theirs.
class OpenMpThreads {
 public:
  explicit OpenMpThreads(int count) : previous_(omp_get_max_threads()) { omp_set_num_threads(std::max(1, count)); }
  ~OpenMpThreads() { omp_set_num_threads(previous_); }
  OpenMpThreads(const OpenMpThreads&) = delete;
  OpenMpThreads& operator=(const OpenMpThreads&) = delete;

 private:
  int previous_;
};

}  // namespace demea
