#pragma once
// A tiny real bundle for tests and fuzz seeds: DEMEA, latent 4, widths 8, trained one epoch on 16
// stretched icospheres (162 vertices, every 4th training sample validating). Header-only, so the
// demea_core suites that include test_meshes.hpp never need the training code.
#include <filesystem>
#include <string>

#include "demea/data/dataset.hpp"
#include "demea/template/template.hpp"
#include "demea/nn/training.hpp"
#include "test_meshes.hpp"

namespace demea::testing {

// Writes the dataset into `data_dir` (train.npy: 12 samples, test.npy: 4, template.ply, meta.json)
// and the bundle to `bundle_path`; returns the template it trained on.
inline MeshTemplate train_tiny_bundle(const std::string& data_dir, const std::string& bundle_path) {
  TemplateOptions template_options;
  template_options.factors = {2, 2, 2, 2};
  const MeshTemplate t = build_template(icosphere(2), template_options);
  std::filesystem::create_directories(data_dir);
  DatasetMeta meta;
  meta.validation = {{"kind", "every_nth"}, {"n", 4}};
  meta.provenance = {{"generator", "tiny test bundle"}};
  NpyWriter train(data_dir + "/train.npy", t.mesh.num_vertices()), test(data_dir + "/test.npy", t.mesh.num_vertices());
  for (int k = 0; k < 16; ++k) {
    Vertices V = t.mesh.V;
    V.col(0) *= 1.0 + 0.05 * k;
    (k < 12 ? train : test).append(V);
    (k < 12 ? meta.train_labels : meta.test_labels).push_back({"a", "s", k});
  }
  train.close();
  test.close();
  write_dataset_files(data_dir, t.mesh, meta);

  TrainOptions options;
  options.network.latent = 4;
  options.network.encoder_widths = {8, 8, 8, 8};
  options.network.decoder_widths = {8, 8, 8, 8, 8};
  options.epochs = 1;
  train_model(data_dir, t, bundle_path, options);
  return t;
}

}  // namespace demea::testing
