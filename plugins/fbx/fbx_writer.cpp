// Binary FBX meshes written by the engine itself. Assimp 5.2's FBX exporter declares every file
// Y-up in centimetres whatever its content, so Blender imported our metre-sized characters a
// hundred times too small and Z-up exports lying down; it also joins coincident vertices, which
// breaks an asset's seam duplicates. Here the file's axes and unit are the ones the export chose,
// and every vertex is written in the asset's own order.
#include <cmath>
#include <string>
#include <vector>

#include "demea/core/error.hpp"
#include "demea/plugin/plugin.hpp"
#include "fbx_document.hpp"

namespace {

using demea::fbx::Record;

// FBX axis triplets (axis index, sign) for up, front and coordinate axes. The data is Y-up facing
// +Z; the Z-up frame maps (x, y, z) to (x, -z, y), so its front is -Y.
struct Axes {
  int up, up_sign, front, front_sign, coord, coord_sign;
};

Axes axes_of(demea::UpAxis up) {
  return up == demea::UpAxis::Y ? Axes{1, 1, 2, 1, 0, 1} : Axes{2, 1, 1, -1, 0, 1};
}

void add_global_settings(Record& settings, const demea::ExportMesh& mesh) {
  settings.child("Version").add_int32(1000);
  Record& p = settings.child("Properties70");
  const Axes a = axes_of(mesh.up);
  const std::pair<const char*, int> integers[] = {
      {"UpAxis", a.up},       {"UpAxisSign", a.up_sign},       {"FrontAxis", a.front},
      {"FrontAxisSign", a.front_sign}, {"CoordAxis", a.coord}, {"CoordAxisSign", a.coord_sign},
      {"OriginalUpAxis", a.up}, {"OriginalUpAxisSign", a.up_sign}};
  for (const auto& [name, value] : integers) p.property(name, "int", "Integer").add_int32(value);
  // Centimetres per file unit; a file in the data's unknown units is taken as centimetres, the
  // format's default.
  const double cm = mesh.metres_per_unit > 0 ? mesh.metres_per_unit * 100.0 : 1.0;
  p.property("UnitScaleFactor", "double", "Number").add_double(cm);
  p.property("OriginalUnitScaleFactor", "double", "Number").add_double(cm);
}

void add_header_extension(Record& header) {
  header.child("FBXHeaderVersion").add_int32(1003);
  header.child("FBXVersion").add_int32(7400);
  header.child("EncryptionType").add_int32(0);
  Record& stamp = header.child("CreationTimeStamp");
  // A fixed time, as the footer's id is fixed: the same mesh always gives the same bytes.
  const std::pair<const char*, int> fields[] = {{"Version", 1000}, {"Year", 1970}, {"Month", 1}, {"Day", 1},
                                                {"Hour", 10},      {"Minute", 0},   {"Second", 0}, {"Millisecond", 0}};
  for (const auto& [name, value] : fields) stamp.child(name).add_int32(value);
  header.child("Creator").add_string("DEMEA " DEMEA_PLUGIN_VERSION);
}

void add_definitions(Record& definitions) {
  definitions.child("Version").add_int32(100);
  definitions.child("Count").add_int32(3);
  for (const char* type : {"GlobalSettings", "Model", "Geometry"})
    definitions.child("ObjectType").add_string(type).child("Count").add_int32(1);
}

void add_geometry(Record& geometry, const demea::ExportMesh& mesh) {
  std::vector<double> positions, normals;
  positions.reserve(static_cast<size_t>(mesh.V.size()));
  normals.reserve(static_cast<size_t>(mesh.N.size()));
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      positions.push_back(mesh.V(i, k));
      normals.push_back(mesh.N(i, k));
    }
  std::vector<int32_t> corners;  // the last corner of each polygon is stored as -(index + 1)
  corners.reserve(static_cast<size_t>(mesh.F.size()));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    corners.push_back(mesh.F(f, 0));
    corners.push_back(mesh.F(f, 1));
    corners.push_back(~mesh.F(f, 2));
  }
  geometry.child("Vertices").add_doubles(positions);
  geometry.child("PolygonVertexIndex").add_int32s(corners);
  geometry.child("GeometryVersion").add_int32(124);
  Record& layer_normals = geometry.child("LayerElementNormal").add_int32(0);
  layer_normals.child("Version").add_int32(101);
  layer_normals.child("Name").add_string("");
  layer_normals.child("MappingInformationType").add_string("ByVertice");
  layer_normals.child("ReferenceInformationType").add_string("Direct");
  layer_normals.child("Normals").add_doubles(normals);
  Record& layer = geometry.child("Layer").add_int32(0);
  layer.child("Version").add_int32(100);
  Record& element = layer.child("LayerElement");
  element.child("Type").add_string("LayerElementNormal");
  element.child("TypedIndex").add_int32(0);
}

class FbxMeshWriter : public demea::MeshWriter {
 public:
  std::vector<std::string> extensions() const override { return {".fbx"}; }
  demea::UpAxis default_up() const override { return demea::UpAxis::Y; }
  // The data's own units: the file declares them (UnitScaleFactor), so every importer rescales.
  double default_scale(const std::string&) const override { return 1.0; }

  void write(std::ostream& out, const demea::ExportMesh& mesh, const std::string& where) const override {
    if (mesh.V.rows() > INT32_MAX / 3) throw demea::Error(where, "too many vertices for an FBX file");
    constexpr int64_t kGeometryId = 1000001, kModelId = 1000002;  // any ids unique in the file
    const std::string name = mesh.name.empty() ? std::string("demea") : mesh.name;

    Record header("FBXHeaderExtension");
    add_header_extension(header);
    const Record file_id = demea::fbx::file_id_record();
    Record creation_time("CreationTime");
    creation_time.add_string("1970-01-01 10:00:00:000");
    Record creator("Creator");
    creator.add_string("DEMEA " DEMEA_PLUGIN_VERSION);
    Record settings("GlobalSettings");
    add_global_settings(settings, mesh);
    Record documents("Documents");
    documents.child("Count").add_int32(1);
    Record& document = documents.child("Document").add_int64(1000000).add_string("Scene").add_string("Scene");
    document.child("Properties70");
    document.child("RootNode").add_int64(0);
    Record references("References");
    Record definitions("Definitions");
    add_definitions(definitions);
    Record objects("Objects");
    add_geometry(objects.child("Geometry").add_int64(kGeometryId).add_string(name + std::string("\0\1Geometry", 10)).add_string("Mesh"),
                 mesh);
    Record& model = objects.child("Model").add_int64(kModelId).add_string(name + std::string("\0\1Model", 7)).add_string("Mesh");
    model.child("Version").add_int32(232);
    model.child("Properties70");
    model.child("Shading").add_bool(true);
    model.child("Culling").add_string("CullingOff");
    Record connections("Connections");
    connections.child("C").add_string("OO").add_int64(kGeometryId).add_int64(kModelId);
    connections.child("C").add_string("OO").add_int64(kModelId).add_int64(0);
    Record takes("Takes");
    takes.child("Current").add_string("");

    const std::string bytes = demea::fbx::serialise_document(
        {&header, &file_id, &creation_time, &creator, &settings, &documents, &references, &definitions, &objects,
         &connections, &takes});
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));  // failures: write_file_atomically
  }
};

void register_fbx(demea::PluginRegistrar& registrar) { registrar.add_mesh_writer(std::make_shared<FbxMeshWriter>()); }

}  // namespace

DEMEA_PLUGIN(register_fbx)
