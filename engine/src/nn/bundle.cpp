#include "nn/bundle.hpp"

#include <c10/util/Exception.h>

#include <cmath>

#include "demea/core/error.hpp"

namespace demea::nn {

namespace {

constexpr const char* kWeightsPrefix = "weights.";

void put_latent_stats(const LatentStats& s, int latent, TensorFile& file) {
  const std::vector<std::pair<const char*, const std::vector<float>*>> fields = {
      {"latent.mean", &s.mean}, {"latent.std", &s.std}, {"latent.min", &s.min}, {"latent.max", &s.max}};
  for (const auto& [name, values] : fields) {
    std::vector<float> v = *values;
    v.resize(static_cast<size_t>(latent), 0.0f);
    file.put_floats(name, v, {latent});
  }
}

std::vector<float> get_finite_floats(const TensorFile& file, const std::string& name, size_t count) {
  auto values = file.get_floats(name);
  if (values.size() != count)
    throw Error(file.source, "tensor " + name + " has " + std::to_string(values.size()) +
                                 " values, expected " + std::to_string(count));
  for (float v : values)
    if (!std::isfinite(v)) throw Error(file.source, "tensor " + name + " holds a non-finite value");
  return values;
}

void put_weights(const torch::nn::Module& network, TensorFile& file) {
  for (const auto& item : network.named_parameters()) {
    auto t = item.value().detach().cpu().to(at::kFloat).contiguous();
    std::vector<float> values(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
    file.put_floats(kWeightsPrefix + item.key(), values, t.sizes().vec());
  }
}

void read_weights(const TensorFile& file, torch::nn::Module& network) {
  at::NoGradGuard no_grad;
  size_t expected = 0;
  for (auto& item : network.named_parameters()) {
    const std::string name = kWeightsPrefix + item.key();
    if (!file.has(name)) throw Error(file.source, "missing tensor " + name);
    const Tensor& stored = file.get(name);
    if (stored.dtype != DType::F32) throw Error(file.source, "tensor " + name + " is not F32");
    if (stored.shape != item.value().sizes().vec())
      throw Error(file.source, "tensor " + name + " has the wrong shape for this architecture");
    auto values = get_finite_floats(file, name, static_cast<size_t>(item.value().numel()));
    item.value().copy_(at::from_blob(values.data(), item.value().sizes(), at::kFloat));
    ++expected;
  }
  size_t stored = 0;
  for (const auto& entry : file.tensors()) stored += entry.first.rfind(kWeightsPrefix, 0) == 0;
  if (stored != expected)
    throw Error(file.source, "the bundle holds " + std::to_string(stored) + " weight tensors, the architecture has " +
                                 std::to_string(expected));
}

template <typename T>
T json_field(const nlohmann::json& j, const char* key, const std::string& source) {
  if (!j.contains(key)) throw Error(source, std::string("metadata lacks '") + key + "'");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw Error(source, std::string("metadata field '") + key + "' has the wrong type");
  }
}

// The bundle's "up_axis" metadata: BundleInfo's when it has an origin, else what the dataset's
// provenance recorded (the trainer copies it in), else +Y.
nlohmann::json up_axis_metadata(const BundleInfo& info) {
  if (!info.up_origin.empty()) return {{"direction", to_string(info.up)}, {"origin", info.up_origin}};
  const nlohmann::json provenance = info.dataset.is_object() ? info.dataset.value("provenance", nlohmann::json::object())
                                                              : nlohmann::json::object();
  if (provenance.contains("up_axis") && provenance["up_axis"].is_string())
    return {{"direction", provenance["up_axis"]}, {"origin", provenance.value("up_axis_origin", "dataset provenance")}};
  return {{"direction", "+Y"}, {"origin", "not recorded"}};
}

void read_up_axis(const nlohmann::json& metadata, const std::string& source, BundleInfo& info) {
  const nlohmann::json up = metadata.contains("up_axis") ? metadata.at("up_axis") : up_axis_metadata(info);
  try {
    info.up = up_direction_from_string(json_field<std::string>(up, "direction", source));
  } catch (const Error& e) {
    throw Error(source, std::string("metadata up_axis: ") + e.what());
  }
  info.up_origin = up.value("origin", "not recorded");
}

}  // namespace

TensorFile make_bundle_file(const BundleContent& content, const MeshTemplate& t, const Autoencoder& network) {
  TensorFile file;
  write_template(t, file);
  put_weights(*network, file);
  file.put_matrix("normalisation.mean", content.normalisation.mean, DType::F32);
  put_latent_stats(content.latent, content.network.latent, file);
  const BundleInfo& info = content.info;
  auto& m = file.metadata;
  m["format_version"] = kBundleFormatVersion;
  m["model"] = content.network.model;
  m["variant"] = content.network.variant;
  m["conv"] = content.network.conv;
  m["latent"] = content.network.latent;
  m["units"] = info.units;
  m["up_axis"] = up_axis_metadata(info);
  m["architecture"] = content.network.to_json();
  m["hyper_parameters"] = info.hyper_parameters;
  m["normalisation"] = {{"kind", "per_vertex_mean_global_std"}, {"scale", content.normalisation.scale}};
  m["dataset"] = info.dataset;
  m["test_errors"] = info.test_errors;
  m["training_curve"] = info.training_curve;
  if (!info.image_encoder.is_null()) m["image_encoder"] = info.image_encoder;
  return file;
}

LoadedBundle read_bundle_file(const TensorFile& file) {
  const std::string& source = file.source;
  const auto& m = file.metadata;
  if (!m.is_object() || !m.contains("format_version"))
    throw Error(source, "not a DEMEA bundle (no format_version in the metadata)");
  const int version = json_field<int>(m, "format_version", source);
  if (version > kBundleFormatVersion)
    throw Error(source, "bundle format version " + std::to_string(version) +
                            " is newer than this DEMEA reads (" + std::to_string(kBundleFormatVersion) +
                            "); update DEMEA");
  if (version < 1) throw Error(source, "invalid bundle format version " + std::to_string(version));

  LoadedBundle out;
  BundleContent& c = out.content;
  try {
    c.network = NetworkConfig::from_json(json_field<nlohmann::json>(m, "architecture", source), source);
    c.info.format_version = version;
    c.info.model = c.network.model;
    c.info.variant = c.network.variant;
    c.info.conv = c.network.conv;
    c.info.latent = c.network.latent;
    c.info.units = json_field<std::string>(m, "units", source);
    c.info.architecture = m.at("architecture");
    c.info.hyper_parameters = m.value("hyper_parameters", nlohmann::json::object());
    c.info.normalisation = json_field<nlohmann::json>(m, "normalisation", source);
    c.info.dataset = m.value("dataset", nlohmann::json::object());
    c.info.test_errors = m.value("test_errors", nlohmann::json::object());
    c.info.training_curve = m.value("training_curve", nlohmann::json::array());
    c.info.image_encoder = m.value("image_encoder", nlohmann::json());
    read_up_axis(m, source, c.info);
    c.normalisation.scale = json_field<double>(c.info.normalisation, "scale", source);
    if (!(c.normalisation.scale > 0) || !std::isfinite(c.normalisation.scale))
      throw Error(source, "normalisation scale must be a positive number");

    out.mesh_template = read_template(file);
    const int n = out.mesh_template.mesh.num_vertices();
    const auto mean = get_finite_floats(file, "normalisation.mean", static_cast<size_t>(n) * 3);
    c.normalisation.mean.resize(n, 3);
    for (size_t i = 0; i < mean.size(); ++i) c.normalisation.mean.data()[i] = mean[i];
    const auto latent = static_cast<size_t>(c.network.latent);
    c.latent.mean = get_finite_floats(file, "latent.mean", latent);
    c.latent.std = get_finite_floats(file, "latent.std", latent);
    c.latent.min = get_finite_floats(file, "latent.min", latent);
    c.latent.max = get_finite_floats(file, "latent.max", latent);

    out.network = Autoencoder(out.mesh_template, c.network, c.normalisation.mean, c.normalisation.scale);
    read_weights(file, *out.network);
    out.network->eval();
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind(source, 0) == 0) throw;
    throw Error(source, what);
  } catch (const c10::Error& e) {
    throw Error(source, std::string("inconsistent bundle: ") + e.what_without_backtrace());
  } catch (const std::exception& e) {
    throw Error(source, std::string("inconsistent bundle: ") + e.what());
  }
  return out;
}

LoadedBundle load_bundle(const std::string& path) { return read_bundle_file(TensorFile::load(path)); }

}  // namespace demea::nn
