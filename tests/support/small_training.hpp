#pragma once
// A small icosphere template, network configurations, deterministic shapes and a dataset folder
// for the training suites (engine_nn_*): small enough that a few epochs take well under a second.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "demea/data/dataset.hpp"
#include "demea/template/template.hpp"
#include "demea/nn/training.hpp"
#include "test_meshes.hpp"

namespace demea::testing {

inline const MeshTemplate& small_template() {
  static const MeshTemplate t = [] {
    TemplateOptions options;
    options.factors = {2, 2, 2, 2};
    return build_template(icosphere(2), options);
  }();
  return t;
}

inline NetworkConfig small_config(const std::string& model, const std::string& variant = "edl",
                                  const std::string& conv = "spiral") {
  NetworkConfig c;
  c.model = model;
  c.variant = c.uses_edl() ? variant : "";
  c.conv = conv;
  c.latent = 4;
  c.encoder_widths = {8, 8, 8, 8};
  c.decoder_widths = {8, 8, 8, 8, 8};
  return c;
}

// Sample k: the sphere stretched along x and bent, deterministic.
inline Vertices shape(int k) {
  Vertices V = small_template().mesh.V;
  for (int i = 0; i < V.rows(); ++i) {
    V(i, 0) *= 1.0 + 0.15 * k;
    V(i, 2) += 0.2 * std::sin(0.7 * k + 2 * V(i, 0));
  }
  return V;
}

// A folder removed with everything in it at the end of the scope.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path = std::filesystem::temp_directory_path() /
           ("demea_nn_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++));
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

// `train_samples` shapes (every 4th one for validation) and 3 test shapes in dir/data.
inline std::string write_dataset(const TempDir& dir, int train_samples = 12) {
  const std::string data = dir / "data";
  std::filesystem::create_directories(data);
  DatasetMeta meta;
  meta.units = "m";
  meta.validation = {{"kind", "every_nth"}, {"n", 4}};
  meta.provenance = {{"generator", "unit test"}};
  {
    NpyWriter train(data + "/train.npy", small_template().mesh.num_vertices());
    for (int k = 0; k < train_samples; ++k) {
      train.append(shape(k % 6));
      meta.train_labels.push_back({"a", "s", k});
    }
    train.close();
    NpyWriter test(data + "/test.npy", small_template().mesh.num_vertices());
    for (int k = 0; k < 3; ++k) {
      test.append(shape(k + 1));
      meta.test_labels.push_back({"a", "t", k});
    }
    test.close();
  }
  write_dataset_files(data, small_template().mesh, meta);
  return data;
}

}  // namespace demea::testing
