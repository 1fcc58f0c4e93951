#pragma once
// The glTF 2.0 buffer builder shared by the mesh and animation writers: one binary buffer with its
// views and accessors, written as a .glb container or as a .gltf JSON file with the buffer
// embedded as a base64 data URI.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <ostream>
#include <string>
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea::detail {

enum class GltfContainer { Binary, Text };  // .glb, .gltf

constexpr uint32_t kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kFloat = 5126, kUnsignedInt = 5125;

// One binary buffer with its views and accessors, each accessor in a view of its own (so no view
// needs a byte stride).
class GlbBuilder {
 public:
  // Appends N x 3 float32 vectors; min/max are recorded (glTF requires them for POSITION).
  int add_vec3(const Vertices& values, bool with_bounds) {
    std::vector<float> data(static_cast<size_t>(values.size()));
    for (Eigen::Index i = 0; i < values.size(); ++i) data[static_cast<size_t>(i)] = static_cast<float>(values.data()[i]);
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

  // The whole file: GLB chunks, or JSON with the buffer as a data URI.
  void write(std::ostream& out, nlohmann::json document, GltfContainer container) const {
    if (container == GltfContainer::Text) return write_text(out, std::move(document));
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
  void write_text(std::ostream& out, nlohmann::json document) const;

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

}  // namespace demea::detail
