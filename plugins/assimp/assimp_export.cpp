#include "assimp_export.hpp"

#include <assimp/material.h>
#include <assimp/scene.h>

#include <assimp/Exporter.hpp>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "demea/core/error.hpp"

namespace demea::detail {
namespace {

// aiScene frees everything below it with delete / delete[]: allocate the same way.
std::unique_ptr<aiScene> make_scene(const ExportMesh& mesh) {
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode(mesh.name);
  scene->mRootNode->mNumMeshes = 1;
  scene->mRootNode->mMeshes = new unsigned[1]{0};
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial*[1]{new aiMaterial()};
  const aiString material_name("demea");
  scene->mMaterials[0]->AddProperty(&material_name, AI_MATKEY_NAME);
  auto* m = new aiMesh();
  m->mName = aiString(mesh.name);
  m->mMaterialIndex = 0;
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m->mNumVertices = static_cast<unsigned>(mesh.V.rows());
  m->mVertices = new aiVector3D[m->mNumVertices];
  m->mNormals = new aiVector3D[m->mNumVertices];
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    m->mVertices[i] = aiVector3D(static_cast<ai_real>(mesh.V(i, 0)), static_cast<ai_real>(mesh.V(i, 1)),
                                 static_cast<ai_real>(mesh.V(i, 2)));
    m->mNormals[i] = aiVector3D(static_cast<ai_real>(mesh.N(i, 0)), static_cast<ai_real>(mesh.N(i, 1)),
                                static_cast<ai_real>(mesh.N(i, 2)));
  }
  m->mNumFaces = static_cast<unsigned>(mesh.F.rows());
  m->mFaces = new aiFace[m->mNumFaces];
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    aiFace& face = m->mFaces[f];
    face.mNumIndices = 3;
    face.mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k) face.mIndices[k] = static_cast<unsigned>(mesh.F(f, k));
  }
  scene->mNumMeshes = 1;
  scene->mMeshes = new aiMesh*[1]{m};
  return scene;
}

// Assimp's Collada exporter declares every file Y-up in metres; state the frame the export chose.
std::string declare_collada_frame(std::string xml, const ExportMesh& mesh, const std::string& where) {
  const auto replace_once = [&](const std::string& from, const std::string& to) {
    const size_t at = xml.find(from);
    if (at == std::string::npos) throw Error(where, "Assimp's Collada exporter wrote no '" + from + "'");
    xml.replace(at, from.size(), to);
  };
  if (mesh.metres_per_unit > 0) {
    const double m = mesh.metres_per_unit;
    const char* name = m == 1.0 ? "meter" : m == 0.01 ? "centimeter" : m == 0.001 ? "millimeter" : "unit";
    std::ostringstream unit;
    unit.precision(17);
    unit << "<unit name=\"" << name << "\" meter=\"" << m << "\" />";
    replace_once("<unit name=\"meter\" meter=\"1\" />", unit.str());
  }
  if (mesh.up == UpAxis::Z) replace_once("<up_axis>Y_UP</up_axis>", "<up_axis>Z_UP</up_axis>");
  return xml;
}

}  // namespace

void write_with_assimp(std::ostream& out, const ExportMesh& mesh, const char* format_id, const std::string& where) {
  const std::unique_ptr<aiScene> scene = make_scene(mesh);
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), format_id, 0);
  if (blob == nullptr) throw Error(where, std::string("Assimp cannot export it: ") + exporter.GetErrorString());
  if (blob->next != nullptr) throw Error(where, "Assimp's exporter wrote more than one file");
  const char* data = static_cast<const char*>(blob->data);
  if (std::string(format_id) == "collada") {
    const std::string xml = declare_collada_frame(std::string(data, blob->size), mesh, where);
    out.write(xml.data(), static_cast<std::streamsize>(xml.size()));
    return;
  }
  out.write(data, static_cast<std::streamsize>(blob->size));
}

}  // namespace demea::detail
