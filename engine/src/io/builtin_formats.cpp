#include "io/builtin_formats.hpp"

#include <assimp/Importer.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/assimp_skinned_source.hpp"
#include "core/mesh_io_formats.hpp"
#include "demea/atomic_file.hpp"
#include "demea/error.hpp"
#include "demea/gltf.hpp"
#include "demea/io/point_cache.hpp"
#include "demea/sequence_io.hpp"
#include "io/assimp_export.hpp"
#include "io/gltf_writer.hpp"

namespace demea::detail {
namespace {

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "cannot open file for reading");
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (content.rfind("\xFE\xFF", 0) == 0 || content.rfind("\xFF\xFE", 0) == 0)
    throw Error(path, "UTF-16 text is not supported (save the file as UTF-8)");
  if (content.rfind("\xEF\xBB\xBF", 0) == 0) content.erase(0, 3);
  return content;
}

using TextParser = TriMesh (*)(const std::string&, std::string_view);

class NativeReader : public MeshReader {
 public:
  NativeReader(std::string extension, TextParser parse) : extension_(std::move(extension)), parse_(parse) {}
  std::vector<std::string> extensions() const override { return {extension_}; }
  TriMesh read(const std::string& path) const override { return parse_(path, read_text_file(path)); }

 private:
  std::string extension_;
  TextParser parse_;
};

// Everything Assimp imports; "*" as well, since Assimp also recognises files by their content.
class AssimpReader : public MeshReader {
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
  TriMesh read(const std::string& path) const override { return read_with_assimp(path); }

 private:
  std::vector<std::string> extensions_;
};

// Y-up by default and the data's own units, except where a format fixes them.
class SimpleMeshWriter : public MeshWriter {
 public:
  using Write = void (*)(std::ostream&, const ExportMesh&, const std::string&);
  SimpleMeshWriter(std::vector<std::string> extensions, UpAxis up, bool metres, Write serialise)
      : extensions_(std::move(extensions)), up_(up), metres_(metres), write_(serialise) {}
  std::vector<std::string> extensions() const override { return extensions_; }
  UpAxis default_up() const override { return up_; }
  double default_scale(const std::string& data_units) const override {
    return metres_ ? units_to_metres(data_units) : 1.0;
  }
  void write(std::ostream& out, const ExportMesh& mesh, const std::string& where) const override {
    write_(out, mesh, where);
  }

 private:
  std::vector<std::string> extensions_;
  UpAxis up_;
  bool metres_;
  Write write_;
};

GltfContainer container_of(const std::string& path) {
  return lowercase_extension(path) == ".gltf" ? GltfContainer::Text : GltfContainer::Binary;
}

void write_obj_file(const std::string& path, const Vertices& V, const Faces& F) {
  write_file_atomically(path, [&](std::ostream& out) { write_obj(out, TriMesh{V, F}); });
}

// The base mesh beside a point cache: frame 0 as OBJ, named like the cache.
std::string base_mesh_path(const std::string& target) {
  return std::filesystem::path(target).replace_extension(".obj").string();
}

enum class CacheFormat { Pc2, Mdd };

class PointCacheWriter : public AnimationWriter {
 public:
  explicit PointCacheWriter(CacheFormat format) : format_(format) {}
  std::vector<std::string> extensions() const override { return {format_ == CacheFormat::Pc2 ? ".pc2" : ".mdd"}; }
  // Blender's Mesh Cache modifier applies the cache with no axis change by default: Blender's Z up.
  UpAxis default_up() const override { return UpAxis::Z; }
  double default_scale(const std::string&) const override { return 1.0; }
  std::vector<std::string> write(const std::string& target, const ExportAnimation& a) const override {
    write_file_atomically(target, [&](std::ostream& out) {
      if (format_ == CacheFormat::Pc2) write_pc2(out, a.frames, target);
      else write_mdd(out, a.frames, a.options.frames_per_second, target);
    });
    const std::string base = base_mesh_path(target);
    write_obj_file(base, a.frames[0], a.F);
    return {target, base};
  }

 private:
  CacheFormat format_;
};

class GltfAnimationWriter : public AnimationWriter {
 public:
  std::vector<std::string> extensions() const override { return {".glb", ".gltf"}; }
  UpAxis default_up() const override { return UpAxis::Y; }
  double default_scale(const std::string& data_units) const override { return units_to_metres(data_units); }
  std::vector<std::string> write(const std::string& target, const ExportAnimation& a) const override {
    write_file_atomically(target, [&](std::ostream& out) { write_gltf_animation(out, a, container_of(target), target); });
    return {target};
  }
};

class FolderWriter : public AnimationWriter {
 public:
  std::vector<std::string> extensions() const override { return {""}; }
  UpAxis default_up() const override { return UpAxis::Y; }
  double default_scale(const std::string&) const override { return 1.0; }
  std::vector<std::string> write(const std::string& target, const ExportAnimation& a) const override {
    std::error_code ec;
    std::filesystem::create_directories(target, ec);
    if (ec) throw Error(target, "cannot create the folder: " + ec.message());
    std::vector<std::string> paths;
    for (size_t i = 0; i < a.frames.size(); ++i) {
      paths.push_back(sequence_frame_path(target, a.options.name, static_cast<int>(i), "obj"));
      write_obj_file(paths.back(), a.frames[i], a.F);
    }
    return paths;
  }
};

}  // namespace

void register_builtin_formats(PluginRegistrar& registrar) {
  registrar.add_skinned_asset_source(make_assimp_skinned_source());
  registrar.add_mesh_reader(std::make_shared<AssimpReader>());  // first: the native readers win
  registrar.add_mesh_reader(std::make_shared<NativeReader>(".obj", &read_obj));
  registrar.add_mesh_reader(std::make_shared<NativeReader>(".ply", &read_ply));
  registrar.add_mesh_reader(std::make_shared<NativeReader>(".off", &read_off));

  const auto y = UpAxis::Y;
  registrar.add_mesh_writer(std::make_shared<SimpleMeshWriter>(
      std::vector<std::string>{".obj"}, y, false,
      [](std::ostream& out, const ExportMesh& m, const std::string&) { write_obj(out, TriMesh{m.V, m.F}); }));
  registrar.add_mesh_writer(std::make_shared<SimpleMeshWriter>(
      std::vector<std::string>{".ply"}, y, false,
      [](std::ostream& out, const ExportMesh& m, const std::string&) { write_ply(out, TriMesh{m.V, m.F}); }));
  registrar.add_mesh_writer(std::make_shared<SimpleMeshWriter>(
      std::vector<std::string>{".glb", ".gltf"}, y, true,
      [](std::ostream& out, const ExportMesh& m, const std::string& where) { write_gltf_mesh(out, m, container_of(where)); }));
  registrar.add_mesh_writer(std::make_shared<SimpleMeshWriter>(
      std::vector<std::string>{".fbx"}, y, false,
      [](std::ostream& out, const ExportMesh& m, const std::string& where) { write_with_assimp(out, m, "fbx", where); }));
  registrar.add_mesh_writer(std::make_shared<SimpleMeshWriter>(
      std::vector<std::string>{".dae"}, y, false,
      [](std::ostream& out, const ExportMesh& m, const std::string& where) { write_with_assimp(out, m, "collada", where); }));
  // STL has no axis convention of its own; slicers and CAD tools take Z as up.
  registrar.add_mesh_writer(std::make_shared<SimpleMeshWriter>(
      std::vector<std::string>{".stl"}, UpAxis::Z, false,
      [](std::ostream& out, const ExportMesh& m, const std::string& where) { write_with_assimp(out, m, "stlb", where); }));

  registrar.add_animation_writer(std::make_shared<FolderWriter>());
  registrar.add_animation_writer(std::make_shared<GltfAnimationWriter>());
  registrar.add_animation_writer(std::make_shared<PointCacheWriter>(CacheFormat::Pc2));
  registrar.add_animation_writer(std::make_shared<PointCacheWriter>(CacheFormat::Mdd));
}

}  // namespace demea::detail
