// Assimp as a plugin: the mesh reader for every format it imports, the skinned-asset source for
// rigged characters, and the Collada and binary STL writers.
#include <assimp/Importer.hpp>

#include "assimp_export.hpp"
#include "assimp_reader.hpp"
#include "assimp_skinned_source.hpp"
#include "demea/plugin/plugin.hpp"

namespace {

// "*" as well, since Assimp also recognises files by their content; the native readers win for
// the extensions they claim.
class AssimpReader : public demea::MeshReader {
 public:
  AssimpReader() : extensions_{"*"} {
    std::string list;  // "*.3ds;*.obj;..."
    Assimp::Importer().GetExtensionList(list);
    size_t start = 0;
    while (start < list.size()) {
      const size_t end = std::min(list.find(';', start), list.size());
      std::string item = list.substr(start, end - start);
      if (item.rfind("*", 0) == 0) item.erase(0, 1);
      if (!item.empty()) extensions_.push_back(item);
      start = end + 1;
    }
  }
  std::vector<std::string> extensions() const override { return extensions_; }
  demea::TriMesh read(const std::string& path) const override { return demea::detail::read_with_assimp(path); }

 private:
  std::vector<std::string> extensions_;
};

void register_assimp(demea::PluginRegistrar& registrar) {
  registrar.add_skinned_asset_source(demea::make_assimp_skinned_source());
  registrar.add_mesh_reader(std::make_shared<AssimpReader>());
  using demea::FunctionMeshWriter;
  registrar.add_mesh_writer(std::make_shared<FunctionMeshWriter>(
      std::vector<std::string>{".dae"}, demea::UpAxis::Y, false,
      [](std::ostream& out, const demea::ExportMesh& m, const std::string& where) {
        demea::detail::write_with_assimp(out, m, "collada", where);
      }));
  // STL has no axis convention of its own; slicers and CAD tools take Z as up.
  registrar.add_mesh_writer(std::make_shared<FunctionMeshWriter>(
      std::vector<std::string>{".stl"}, demea::UpAxis::Z, false,
      [](std::ostream& out, const demea::ExportMesh& m, const std::string& where) {
        demea::detail::write_with_assimp(out, m, "stlb", where);
      }));
}

}  // namespace

DEMEA_FALLBACK_PLUGIN(register_assimp)
