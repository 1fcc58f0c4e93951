// The engine's own mesh codecs as formats: OBJ, PLY and OFF meshes, and folders of numbered OBJ
// frames for animations.
#include <filesystem>

#include "demea/core/error.hpp"
#include "demea/io/mesh_codecs.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/plugin/plugin.hpp"
#include "demea/io/sequence_io.hpp"

namespace {

using demea::TriMesh;
using TextParser = TriMesh (*)(const std::string&, std::string_view);

class NativeReader : public demea::MeshReader {
 public:
  NativeReader(std::string extension, TextParser parse) : extension_(std::move(extension)), parse_(parse) {}
  std::vector<std::string> extensions() const override { return {extension_}; }
  TriMesh read(const std::string& path) const override { return parse_(path, demea::detail::read_mesh_text(path)); }

 private:
  std::string extension_;
  TextParser parse_;
};

class FolderWriter : public demea::AnimationWriter {
 public:
  std::vector<std::string> extensions() const override { return {""}; }
  demea::UpAxis default_up() const override { return demea::UpAxis::Y; }
  double default_scale(const std::string&) const override { return 1.0; }
  std::vector<std::string> write(const std::string& target, const demea::ExportAnimation& a) const override {
    std::error_code ec;
    std::filesystem::create_directories(target, ec);
    if (ec) throw demea::Error(target, "cannot create the folder: " + ec.message());
    std::vector<std::string> paths;
    for (size_t i = 0; i < a.frames.size(); ++i) {
      paths.push_back(demea::sequence_frame_path(target, a.options.name, static_cast<int>(i), "obj"));
      demea::save_obj(paths.back(), TriMesh{a.frames[i], a.F});
    }
    return paths;
  }
};

void register_native(demea::PluginRegistrar& registrar) {
  registrar.add_mesh_reader(std::make_shared<NativeReader>(".obj", &demea::detail::read_obj));
  registrar.add_mesh_reader(std::make_shared<NativeReader>(".ply", &demea::detail::read_ply));
  registrar.add_mesh_reader(std::make_shared<NativeReader>(".off", &demea::detail::read_off));
  using demea::FunctionMeshWriter;
  registrar.add_mesh_writer(std::make_shared<FunctionMeshWriter>(
      std::vector<std::string>{".obj"}, demea::UpAxis::Y, false,
      [](std::ostream& out, const demea::ExportMesh& m, const std::string&) { demea::detail::write_obj(out, TriMesh{m.V, m.F}); }));
  registrar.add_mesh_writer(std::make_shared<FunctionMeshWriter>(
      std::vector<std::string>{".ply"}, demea::UpAxis::Y, false,
      [](std::ostream& out, const demea::ExportMesh& m, const std::string&) { demea::detail::write_ply(out, TriMesh{m.V, m.F}); }));
  registrar.add_animation_writer(std::make_shared<FolderWriter>());
}

}  // namespace

DEMEA_PLUGIN(register_native)
