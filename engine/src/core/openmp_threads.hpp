#pragma once
// Scopes over OpenMP's thread count (LibTorch's, oneDNN's and OpenBLAS's regions all take it).
#include <omp.h>

namespace demea {

// For its scope the calling thread's OpenMP regions run on one thread. The count is an ICV of
// the calling thread alone (libgomp), so other threads keep theirs.
class OneOpenMpThread {
 public:
  OneOpenMpThread() : threads_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~OneOpenMpThread() { omp_set_num_threads(threads_); }
  OneOpenMpThread(const OneOpenMpThread&) = delete;
  OneOpenMpThread& operator=(const OneOpenMpThread&) = delete;

 private:
  int threads_;
};

}  // namespace demea
