#pragma once
// Reading and writing .demea bundles: one TensorFile with the template ("template.*"), the
// weights ("weights.<parameter name>", F32), the normalisation, the latent statistics and the
// metadata (format_version, architecture, hyper-parameters, units, provenance, errors, curve).
#include <memory>
#include <string>

#include "demea/nn/model.hpp"
#include "demea/io/tensor_file.hpp"
#include "nn/network.hpp"

namespace demea::nn {

constexpr int kBundleFormatVersion = 1;

struct Normalisation {
  Vertices mean;       // per-vertex mean of the training set
  double scale = 1.0;  // global std of all centred training coordinates
};

// Everything in a bundle except the weights.
struct BundleContent {
  BundleInfo info;
  NetworkConfig network;
  Normalisation normalisation;
  LatentStats latent;
};

struct LoadedBundle {
  BundleContent content;
  MeshTemplate mesh_template;
  Autoencoder network{nullptr};
};


// The bundle as a TensorFile (the caller may add more tensors, as the checkpoint does).
TensorFile make_bundle_file(const BundleContent& content, const MeshTemplate& t, const Autoencoder& network);
// Validates version, metadata, template and weights; throws demea::Error(file.source, ...).
LoadedBundle read_bundle_file(const TensorFile& file);
LoadedBundle load_bundle(const std::string& path);

}  // namespace demea::nn
