#pragma once
// Shared machinery of the generators: a portable deterministic random stream and a writer that
// makes samples in parallel chunks and streams them, in order, into train.npy and test.npy.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "demea/data/dataset.hpp"

namespace demea::detail {

// splitmix64 over (seed, stream): the same numbers on every platform and standard library.
class RandomStream {
 public:
  RandomStream(uint64_t seed, uint64_t stream);
  uint64_t next();
  double uniform(double lo, double hi);  // [lo, hi)
 private:
  uint64_t state_;
};

// Fills xyz (vertices x 3 floats) for sample `index` and returns its label. Called concurrently
// from several threads with different indices.
using SampleMaker = std::function<SampleLabel(int64_t index, float* xyz)>;

// Samples [0, count - test_count) go to train.npy, the rest to test.npy; meta's labels are filled
// in. Creates `dir`. Throws Cancelled (leaving no partial files) when progress asks to stop.
void write_generated_dataset(const std::string& dir, const TriMesh& template_mesh, DatasetMeta meta,
                             int64_t count, int64_t test_count, const SampleMaker& make,
                             const Progress& progress);

// The dataset files a generator writes into `dir` (train.npy, test.npy, template.ply, meta.json):
// unless commit() is called (all four written), the destructor removes those of them that were
// not there before, so a full disk, an error or a cancel leaves no partial dataset that would
// open as one (the folder stays, empty).
class DatasetFilesGuard {
 public:
  explicit DatasetFilesGuard(const std::string& dir);
  ~DatasetFilesGuard();
  DatasetFilesGuard(const DatasetFilesGuard&) = delete;
  DatasetFilesGuard& operator=(const DatasetFilesGuard&) = delete;
  void commit() { committed_ = true; }

 private:
  std::string dir_;
  bool committed_ = false;
  std::vector<std::string> new_files_;
};

// round(count * fraction), at least 1 when fraction > 0 and count > 1; checked: fraction in [0, 1).
int64_t test_count_for(int64_t count, double fraction);

}  // namespace demea::detail
