// glTF 2.0 meshes and morph-target animations, binary (.glb) or text (.gltf) with embedded buffers.
#include <algorithm>
#include <cctype>
#include <filesystem>

#include "demea/io/atomic_file.hpp"
#include "demea/io/gltf.hpp"
#include "demea/plugin/plugin.hpp"
#include "gltf_writer.hpp"

namespace {

using demea::detail::GltfContainer;

GltfContainer container_of(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
  return extension == ".gltf" ? GltfContainer::Text : GltfContainer::Binary;
}

class GltfAnimationWriter : public demea::AnimationWriter {
 public:
  std::vector<std::string> extensions() const override { return {".glb", ".gltf"}; }
  demea::UpAxis default_up() const override { return demea::UpAxis::Y; }
  double default_scale(const std::string& data_units) const override { return demea::units_to_metres(data_units); }
  std::vector<std::string> write(const std::string& target, const demea::ExportAnimation& a) const override {
    demea::write_file_atomically(
        target, [&](std::ostream& out) { demea::detail::write_gltf_animation(out, a, container_of(target), target); });
    return {target};
  }
};

void register_gltf(demea::PluginRegistrar& registrar) {
  registrar.add_mesh_writer(std::make_shared<demea::FunctionMeshWriter>(
      std::vector<std::string>{".glb", ".gltf"}, demea::UpAxis::Y, true,
      [](std::ostream& out, const demea::ExportMesh& m, const std::string& where) {
        demea::detail::write_gltf_mesh(out, m, container_of(where));
      }));
  registrar.add_animation_writer(std::make_shared<GltfAnimationWriter>());
}

}  // namespace

DEMEA_PLUGIN(register_gltf)
