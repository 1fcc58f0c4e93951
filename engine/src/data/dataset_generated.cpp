#include "dataset_generated.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "demea/core/error.hpp"

namespace demea::detail {

RandomStream::RandomStream(uint64_t seed, uint64_t stream) : state_(seed * 0x9E3779B97F4A7C15ULL ^ (stream + 0x632BE59BD9B4E019ULL)) {
  next();
  next();
}

uint64_t RandomStream::next() {
  uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double RandomStream::uniform(double lo, double hi) {
  return lo + (hi - lo) * (double(next() >> 11) * (1.0 / 9007199254740992.0));
}

int64_t test_count_for(int64_t count, double fraction) {
  if (!(fraction >= 0 && fraction < 1)) throw Error("--test-fraction must be in [0, 1)");
  // At least one test sample when there is a test split at all: `data pose --count 4` left none,
  // and reading the empty test.npy back failed.
  const int64_t rounded = static_cast<int64_t>(std::llround(double(count) * fraction));
  return fraction > 0 && count > 1 ? std::max<int64_t>(rounded, 1) : rounded;
}

DatasetFilesGuard::DatasetFilesGuard(const std::string& dir) : dir_(dir) {
  std::error_code ec;
  for (const char* name : {"train.npy", "test.npy", "template.ply", "meta.json"})
    if (!std::filesystem::exists(std::filesystem::path(dir) / name, ec)) new_files_.push_back(name);
}

DatasetFilesGuard::~DatasetFilesGuard() {
  if (committed_) return;
  std::error_code ec;
  for (const std::string& name : new_files_) std::filesystem::remove(std::filesystem::path(dir_) / name, ec);
}

void write_generated_dataset(const std::string& dir, const TriMesh& template_mesh, DatasetMeta meta,
                             int64_t count, int64_t test_count, const SampleMaker& make,
                             const Progress& progress) {
  if (count < 1) throw Error("--count must be at least 1");
  DatasetFilesGuard guard(dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) throw Error(dir, "cannot create the output folder");
  const int64_t vertices = template_mesh.num_vertices();
  const int64_t train_count = count - test_count;
  NpyWriter train((std::filesystem::path(dir) / "train.npy").string(), vertices);
  NpyWriter test((std::filesystem::path(dir) / "test.npy").string(), vertices);
  meta.train_labels.assign(size_t(train_count), {});
  meta.test_labels.assign(size_t(test_count), {});
  constexpr int64_t kChunk = 256;
  std::vector<float> buffer(size_t(kChunk * vertices * 3));
  std::vector<SampleLabel> labels(static_cast<size_t>(kChunk));
  for (int64_t start = 0; start < count; start += kChunk) {
    const int64_t end = std::min(count, start + kChunk);
    bool failed = false;
    std::string failure;
#pragma omp parallel for schedule(dynamic, 4)
    for (int64_t i = start; i < end; ++i) {
      try {
        labels[size_t(i - start)] = make(i, buffer.data() + (i - start) * vertices * 3);
      } catch (const std::exception& e) {
#pragma omp critical
        {
          failed = true;
          failure = e.what();
        }
      }
    }
    if (failed) throw Error(dir, "generating a sample failed: " + failure);
    for (int64_t i = start; i < end; ++i) {
      const float* xyz = buffer.data() + (i - start) * vertices * 3;
      if (i < train_count) {
        train.append(xyz);
        meta.train_labels[size_t(i)] = labels[size_t(i - start)];
      } else {
        test.append(xyz);
        meta.test_labels[size_t(i - train_count)] = labels[size_t(i - start)];
      }
    }
    if (!progress.update(end, count, "generated")) throw Cancelled();
  }
  train.close();
  test.close();
  write_dataset_files(dir, template_mesh, meta);
  guard.commit();
}

}  // namespace demea::detail
