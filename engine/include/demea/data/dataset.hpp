#pragma once
// Datasets in the Neural 3DMM layout: a folder with template.ply, train.npy and test.npy
// (float32, samples x vertices x 3) and meta.json (units, labels, validation rule, provenance).
// NPY files are memory-mapped, so a dataset larger than RAM is read with flat memory.
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "demea/geometry/mesh.hpp"
#include "demea/core/progress.hpp"

namespace demea {

// A read-only, memory-mapped float32 array of shape [samples, vertices, 3] (C order, little
// endian, NPY format 1.0/2.0/3.0). open() validates magic, dtype, order, shape and file length and
// throws demea::Error(path, ...) naming the problem. Finite values are checked by check_dataset.
class NpyArray {
 public:
  static NpyArray open(const std::string& path);
  NpyArray() = default;
  NpyArray(NpyArray&&) noexcept;
  NpyArray& operator=(NpyArray&&) noexcept;
  ~NpyArray();

  int64_t samples() const { return shape_[0]; }
  int64_t vertices() const { return shape_[1]; }
  const float* sample(int64_t i) const { return data_ + i * shape_[1] * 3; }
  Vertices sample_vertices(int64_t i) const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  const float* data_ = nullptr;
  void* map_ = nullptr;
  size_t map_size_ = 0;
  int64_t shape_[2] = {0, 0};
};

// Streams samples into a new NPY file (header rewritten with the final count on close), written
// to a temporary file and renamed on close(). Never holds more than one sample in memory.
class NpyWriter {
 public:
  NpyWriter(const std::string& path, int64_t vertices);
  ~NpyWriter();  // removes the temporary file if close() was not reached
  void append(const Vertices& sample);
  void append(const float* xyz);  // vertices x 3 floats
  void close();
  int64_t count() const { return count_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int64_t count_ = 0;
};

struct SampleLabel {
  std::string identity;
  std::string sequence;  // sequence, clip or expression
  int frame = 0;
};

struct DatasetMeta {
  std::string units = "m";  // "m", "cm" or "mm"
  std::vector<SampleLabel> train_labels, test_labels;
  // {"kind": "every_nth", "n": 10} (every n-th training sample validates) or
  // {"kind": "identities", "values": [...]} or {"kind": "sequences", "values": [...]}.
  nlohmann::json validation = {{"kind", "every_nth"}, {"n", 10}};
  nlohmann::json provenance = nlohmann::json::object();  // source package/version, generator, seed
  // Named vertex sets of the template (ascending indices), e.g. "extremities" (the hands and feet
  // of a body, the fingertips of a hand): evaluation reports its artifact figures over each too.
  std::map<std::string, std::vector<int>> regions;

  nlohmann::json to_json() const;
  static DatasetMeta from_json(const nlohmann::json& j, const std::string& source);
};

class Dataset {
 public:
  // Throws demea::Error naming the bad file. A folder without meta.json (Neural 3DMM layout) gets
  // `default_units` and labels "unknown" with frame = sample index.
  static Dataset open(const std::string& dir, const std::string& default_units = "m");

  const std::string& dir() const { return dir_; }
  const TriMesh& template_mesh() const { return template_; }
  const NpyArray& train() const { return train_; }
  const NpyArray& test() const { return test_; }
  const DatasetMeta& meta() const { return meta_; }

  // Indices into train() after applying the validation rule.
  std::vector<int64_t> training_indices() const;
  std::vector<int64_t> validation_indices() const;

 private:
  std::string dir_;
  TriMesh template_;
  NpyArray train_, test_;
  DatasetMeta meta_;
};

// Writes template.ply and meta.json for a dataset whose train.npy/test.npy were streamed with
// NpyWriter (atomic writes).
void write_dataset_files(const std::string& dir, const TriMesh& template_mesh, const DatasetMeta& meta);

// Full validation: shapes against the template, all values finite, label counts matching the
// sample counts. Returns a report with counts per split and identity; "ok" false with "errors".
// Report keys: ok, errors, units, vertices, faces, has_meta, provenance, validation (+ samples),
// train/test {samples, identities {name: count}, sequences}. Throws Cancelled when cancelled.
nlohmann::json check_dataset(const std::string& dir, const Progress& progress = {});
// The same for a folder without meta.json whose units are known to the caller.
nlohmann::json check_dataset(const std::string& dir, const std::string& default_units,
                             const Progress& progress = {});

}  // namespace demea
