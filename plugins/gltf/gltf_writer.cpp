#include "gltf_writer.hpp"

#include <Eigen/Dense>

#include <cmath>

#include "demea/core/error.hpp"

namespace demea::detail {
namespace {

std::string base64(const std::vector<char>& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t chunk = static_cast<uint32_t>(static_cast<unsigned char>(bytes[i])) << 16;
    if (i + 1 < bytes.size()) chunk |= static_cast<uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    if (i + 2 < bytes.size()) chunk |= static_cast<uint32_t>(static_cast<unsigned char>(bytes[i + 2]));
    out += table[(chunk >> 18) & 63];
    out += table[(chunk >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(chunk >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[chunk & 63] : '=';
  }
  return out;
}

nlohmann::json scene_document(const std::string& name, nlohmann::json mesh) {
  mesh["name"] = name;
  nlohmann::json node = {{"name", name}, {"mesh", 0}};
  return {{"asset", {{"version", "2.0"}, {"generator", "DEMEA Studio (libdemea)"}}},
          {"scene", 0},
          {"scenes", {{{"name", name}, {"nodes", {0}}}}},
          {"nodes", {node}},
          {"meshes", {mesh}}};
}

// Least-squares weights of frame offset D over the given target offsets (one or two).
std::vector<double> fit_weights(const Vertices& D, const std::vector<const Vertices*>& targets) {
  const Eigen::Index n = D.size();
  Eigen::MatrixXd A(n, static_cast<Eigen::Index>(targets.size()));
  for (size_t k = 0; k < targets.size(); ++k)
    A.col(static_cast<Eigen::Index>(k)) = Eigen::Map<const Eigen::VectorXd>(targets[k]->data(), n);
  const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(D.data(), n);
  const Eigen::VectorXd w = A.colPivHouseholderQr().solve(b);
  std::vector<double> out(static_cast<size_t>(w.size()));
  for (Eigen::Index k = 0; k < w.size(); ++k) out[static_cast<size_t>(k)] = std::isfinite(w[k]) ? w[k] : 0.0;
  return out;
}

}  // namespace

void GlbBuilder::write_text(std::ostream& out, nlohmann::json document) const {
  document["buffers"] = {{{"byteLength", binary_.size()},
                          {"uri", "data:application/octet-stream;base64," + base64(binary_)}}};
  document["bufferViews"] = views_;
  document["accessors"] = accessors_;
  const std::string json = document.dump(1);
  out.write(json.data(), static_cast<std::streamsize>(json.size()));
  out << '\n';
}

void write_gltf_mesh(std::ostream& out, const ExportMesh& mesh, GltfContainer container) {
  GlbBuilder builder;
  nlohmann::json attributes = {{"POSITION", builder.add_vec3(mesh.V, true)}, {"NORMAL", builder.add_vec3(mesh.N, false)}};
  nlohmann::json primitive = {{"attributes", attributes}, {"indices", builder.add_indices(mesh.F)}, {"mode", 4}};
  builder.write(out, scene_document(mesh.name, {{"primitives", nlohmann::json::array({primitive})}}), container);
}

std::vector<size_t> gltf_target_frames(size_t frame_count, const ExportOptions& options) {
  const size_t later = frame_count > 0 ? frame_count - 1 : 0;
  const auto limit = static_cast<size_t>(std::max(options.max_morph_targets, 1));
  const bool baked = options.encoding == AnimationEncoding::BakedKeyframes ||
                     (options.encoding == AnimationEncoding::Auto && later > limit);
  std::vector<size_t> frames;
  if (!baked || later <= limit) {
    for (size_t i = 1; i <= later; ++i) frames.push_back(i);
    return frames;
  }
  for (size_t j = 1; j <= limit; ++j)
    frames.push_back(static_cast<size_t>(std::llround(static_cast<double>(j * later) / static_cast<double>(limit))));
  return frames;  // strictly increasing, ends at the last frame: later > limit
}

void write_gltf_animation(std::ostream& out, const ExportAnimation& animation, GltfContainer container,
                          const std::string& where) {
  const auto& frames = animation.frames;
  const ExportOptions& options = animation.options;
  if (options.max_morph_targets < 1) throw Error(where, "at least one morph target must be allowed");
  GlbBuilder builder;
  const Vertices base_normals = export_normals(frames[0], animation.F, animation.representative);
  nlohmann::json attributes = {{"POSITION", builder.add_vec3(frames[0], true)},
                               {"NORMAL", builder.add_vec3(base_normals, false)}};
  nlohmann::json primitive = {{"attributes", attributes}, {"indices", builder.add_indices(animation.F)}, {"mode", 4}};
  const std::vector<size_t> keys = gltf_target_frames(frames.size(), options);
  std::vector<Vertices> offsets;
  nlohmann::json targets = nlohmann::json::array(), names = nlohmann::json::array();
  for (size_t key : keys) {
    offsets.push_back(frames[key] - frames[0]);
    const Vertices normal_offsets = export_normals(frames[key], animation.F, animation.representative) - base_normals;
    targets.push_back({{"POSITION", builder.add_vec3(offsets.back(), true)},
                       {"NORMAL", builder.add_vec3(normal_offsets, false)}});
    names.push_back("frame_" + std::to_string(key));
  }
  nlohmann::json mesh = {{"primitives", nlohmann::json::array({primitive})}};
  nlohmann::json document;
  if (keys.empty()) {
    document = scene_document(options.name, mesh);
  } else {
    primitive["targets"] = targets;
    mesh["primitives"] = nlohmann::json::array({primitive});
    mesh["weights"] = std::vector<float>(keys.size(), 0.f);
    mesh["extras"] = {{"targetNames", names}};
    const size_t n = keys.size();
    std::vector<float> times(frames.size()), weights(frames.size() * n, 0.f);
    size_t segment = 0;  // keys[segment - 1] <= i <= keys[segment], with key 0 = frame 0
    for (size_t i = 0; i < frames.size(); ++i) {
      times[i] = static_cast<float>(static_cast<double>(i) / options.frames_per_second);
      if (i == 0) continue;
      while (keys[segment] < i) ++segment;
      if (keys[segment] == i) {
        weights[i * n + segment] = 1.f;
        continue;
      }
      std::vector<const Vertices*> around{&offsets[segment]};
      if (segment > 0) around.insert(around.begin(), &offsets[segment - 1]);
      const std::vector<double> w = fit_weights(frames[i] - frames[0], around);
      weights[i * n + segment] = static_cast<float>(w.back());
      if (segment > 0) weights[i * n + segment - 1] = static_cast<float>(w.front());
    }
    const int input = builder.add_scalars(times, true), output = builder.add_scalars(weights, false);
    document = scene_document(options.name, mesh);
    document["animations"] = {
        {{"name", options.name},
         {"samplers", {{{"input", input}, {"output", output}, {"interpolation", "LINEAR"}}}},
         {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}}}};
  }
  builder.write(out, document, container);
}

}  // namespace demea::detail
