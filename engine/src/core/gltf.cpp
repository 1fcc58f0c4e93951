#include "demea/gltf.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "demea/atomic_file.hpp"
#include "demea/error.hpp"
#include "demea/mesh_io.hpp"
#include "mesh_io_formats.hpp"

namespace demea {

namespace {

constexpr uint32_t kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kFloat = 5126, kUnsignedInt = 5125;

// One binary buffer with its views and accessors, each accessor in a view of its own (so no view
// needs a byte stride).
class GlbBuilder {
 public:
  // Appends N x 3 float32 vectors; min/max are recorded (glTF requires them for POSITION).
  int add_vec3(const Vertices& values, double scale, bool with_bounds) {
    std::vector<float> data(static_cast<size_t>(values.size()));
    for (Eigen::Index i = 0; i < values.size(); ++i) data[static_cast<size_t>(i)] = static_cast<float>(values.data()[i] * scale);
    nlohmann::json accessor = {{"componentType", kFloat}, {"count", values.rows()}, {"type", "VEC3"}};
    if (with_bounds) {
      std::vector<float> lo(3, 0.f), hi(3, 0.f);
      for (int c = 0; c < 3 && values.rows() > 0; ++c) {
        lo[static_cast<size_t>(c)] = hi[static_cast<size_t>(c)] = data[static_cast<size_t>(c)];
        for (Eigen::Index i = 0; i < values.rows(); ++i) {
          lo[static_cast<size_t>(c)] = std::min(lo[static_cast<size_t>(c)], data[static_cast<size_t>(3 * i + c)]);
          hi[static_cast<size_t>(c)] = std::max(hi[static_cast<size_t>(c)], data[static_cast<size_t>(3 * i + c)]);
        }
      }
      accessor["min"] = lo;
      accessor["max"] = hi;
    }
    return add_accessor(data.data(), data.size() * sizeof(float), kArrayBuffer, std::move(accessor));
  }

  int add_indices(const Faces& F) {
    std::vector<uint32_t> data(static_cast<size_t>(F.size()));
    for (Eigen::Index i = 0; i < F.size(); ++i) data[static_cast<size_t>(i)] = static_cast<uint32_t>(F.data()[i]);
    nlohmann::json accessor = {{"componentType", kUnsignedInt}, {"count", F.size()}, {"type", "SCALAR"}};
    return add_accessor(data.data(), data.size() * sizeof(uint32_t), kElementArrayBuffer, std::move(accessor));
  }

  int add_scalars(const std::vector<float>& data, bool with_bounds) {
    nlohmann::json accessor = {{"componentType", kFloat}, {"count", data.size()}, {"type", "SCALAR"}};
    if (with_bounds && !data.empty()) {
      accessor["min"] = {*std::min_element(data.begin(), data.end())};
      accessor["max"] = {*std::max_element(data.begin(), data.end())};
    }
    return add_accessor(data.data(), data.size() * sizeof(float), 0, std::move(accessor));
  }

  void write(std::ostream& out, nlohmann::json document) const {
    document["buffers"] = {{{"byteLength", binary_.size()}}};
    document["bufferViews"] = views_;
    document["accessors"] = accessors_;
    std::string json = document.dump();
    json.resize((json.size() + 3) / 4 * 4, ' ');
    std::vector<char> binary = binary_;
    binary.resize((binary.size() + 3) / 4 * 4, 0);
    const uint32_t total = static_cast<uint32_t>(12 + 8 + json.size() + 8 + binary.size());
    const uint32_t header[3] = {0x46546C67u /* "glTF" */, 2u, total};
    out.write(reinterpret_cast<const char*>(header), sizeof header);
    const uint32_t json_chunk[2] = {static_cast<uint32_t>(json.size()), 0x4E4F534Au /* "JSON" */};
    out.write(reinterpret_cast<const char*>(json_chunk), sizeof json_chunk);
    out.write(json.data(), static_cast<std::streamsize>(json.size()));
    const uint32_t binary_chunk[2] = {static_cast<uint32_t>(binary.size()), 0x004E4942u /* "BIN\0" */};
    out.write(reinterpret_cast<const char*>(binary_chunk), sizeof binary_chunk);
    out.write(binary.data(), static_cast<std::streamsize>(binary.size()));
  }

 private:
  int add_accessor(const void* data, size_t bytes, uint32_t target, nlohmann::json accessor) {
    const size_t offset = binary_.size();  // always a multiple of 4: every element is 4 bytes
    binary_.resize(offset + bytes);
    if (bytes > 0) std::memcpy(binary_.data() + offset, data, bytes);
    nlohmann::json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}};
    if (target != 0) view["target"] = target;
    views_.push_back(view);
    accessor["bufferView"] = views_.size() - 1;
    accessors_.push_back(accessor);
    return static_cast<int>(accessors_.size()) - 1;
  }

  std::vector<char> binary_;
  nlohmann::json views_ = nlohmann::json::array(), accessors_ = nlohmann::json::array();
};

nlohmann::json scene_document(const GltfOptions& options, nlohmann::json mesh) {
  mesh["name"] = options.name;
  nlohmann::json node = {{"name", options.name}, {"mesh", 0}};
  return {{"asset", {{"version", "2.0"}, {"generator", "DEMEA Studio (libdemea)"}}},
          {"scene", 0},
          {"scenes", {{{"name", options.name}, {"nodes", {0}}}}},
          {"nodes", {node}},
          {"meshes", {mesh}}};
}

void check_scale(const std::string& path, const GltfOptions& options) {
  if (!(options.scale > 0) || !std::isfinite(options.scale)) throw Error(path, "glTF scale must be positive");
}

}  // namespace

double units_to_metres(const std::string& units) {
  if (units == "m") return 1.0;
  if (units == "cm") return 0.01;
  if (units == "mm") return 0.001;
  throw Error("unknown units '" + units + "' (expected m, cm or mm)");
}

void save_mesh_in_units(const std::string& path, const TriMesh& mesh, const std::string& units) {
  if (detail::lowercase_extension(path) != ".glb") return save_mesh(path, mesh);
  GltfOptions options;
  options.scale = units_to_metres(units);
  save_glb(path, mesh, options);
}

void save_glb(const std::string& path, const TriMesh& mesh, const GltfOptions& options) {
  validate_mesh(mesh, path);
  check_scale(path, options);
  GlbBuilder builder;
  nlohmann::json attributes = {{"POSITION", builder.add_vec3(mesh.V, options.scale, true)},
                               {"NORMAL", builder.add_vec3(vertex_normals(mesh.V, mesh.F), 1.0, false)}};
  nlohmann::json primitive = {{"attributes", attributes}, {"indices", builder.add_indices(mesh.F)}, {"mode", 4}};
  const auto document = scene_document(options, {{"primitives", {primitive}}});
  write_file_atomically(path, [&](std::ostream& out) { builder.write(out, document); });
}

void save_glb_animation(const std::string& path, const std::vector<Vertices>& frames, const Faces& F,
                        const GltfOptions& options) {
  if (frames.empty()) throw Error(path, "an animation needs at least one frame");
  if (!(options.frames_per_second > 0) || !std::isfinite(options.frames_per_second))
    throw Error(path, "the frame rate must be positive");
  check_scale(path, options);
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].rows() != frames[0].rows())
      throw Error(path, "frame " + std::to_string(i) + " has " + std::to_string(frames[i].rows()) +
                            " vertices, frame 0 has " + std::to_string(frames[0].rows()));
    validate_mesh(TriMesh{frames[i], F}, path + " (frame " + std::to_string(i) + ")");
  }
  GlbBuilder builder;
  const Vertices base_normals = vertex_normals(frames[0], F);
  nlohmann::json attributes = {{"POSITION", builder.add_vec3(frames[0], options.scale, true)},
                               {"NORMAL", builder.add_vec3(base_normals, 1.0, false)}};
  nlohmann::json primitive = {{"attributes", attributes}, {"indices", builder.add_indices(F)}, {"mode", 4}};
  const size_t targets = frames.size() - 1;
  nlohmann::json target_list = nlohmann::json::array(), names = nlohmann::json::array();
  for (size_t i = 1; i < frames.size(); ++i) {
    const Vertices offsets = frames[i] - frames[0];
    const Vertices normal_offsets = vertex_normals(frames[i], F) - base_normals;
    target_list.push_back({{"POSITION", builder.add_vec3(offsets, options.scale, true)},
                           {"NORMAL", builder.add_vec3(normal_offsets, 1.0, false)}});
    names.push_back("frame_" + std::to_string(i));
  }
  nlohmann::json mesh = {{"primitives", {primitive}}};
  nlohmann::json animations = nlohmann::json::array();
  if (targets > 0) {
    primitive["targets"] = target_list;
    mesh["primitives"] = {primitive};
    mesh["weights"] = std::vector<float>(targets, 0.f);
    mesh["extras"] = {{"targetNames", names}};
    std::vector<float> times(frames.size()), weights(frames.size() * targets, 0.f);
    for (size_t i = 0; i < frames.size(); ++i) {
      times[i] = static_cast<float>(static_cast<double>(i) / options.frames_per_second);
      if (i > 0) weights[i * targets + (i - 1)] = 1.f;
    }
    const int input = builder.add_scalars(times, true), output = builder.add_scalars(weights, false);
    animations.push_back({{"name", options.name},
                          {"samplers", {{{"input", input}, {"output", output}, {"interpolation", "LINEAR"}}}},
                          {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}}});
  }
  auto document = scene_document(options, mesh);
  if (!animations.empty()) document["animations"] = animations;
  write_file_atomically(path, [&](std::ostream& out) { builder.write(out, document); });
}

}  // namespace demea
