#include "export_choices.hpp"

#include <QObject>
#include <algorithm>

#include "demea/plugin/plugin_registry.hpp"

namespace demea::studio {
namespace {

struct Known {
  const char* extension;
  const char* label;
};

const Known kKnown[] = {
    {".glb", "glTF binary (.glb, metres)"},
    {".gltf", "glTF text (.gltf, metres)"},
    {".fbx", "FBX (Autodesk tools, Unity, Unreal)"},
    {".dae", "Collada (.dae)"},
    {".obj", "Wavefront OBJ"},
    {".ply", "PLY"},
    {".stl", "STL (3D printing, Z up)"},
    {".pc2", "PC2 point cache + base OBJ (Blender, 3ds Max; Z up)"},
    {".mdd", "MDD point cache + base OBJ (Blender, LightWave; Z up)"},
    {"", "OBJ frames in a folder"},
};

std::vector<std::string> handled(ExportKind kind) {
  std::vector<std::string> extensions;
  for (const auto& plugin : loaded_plugins()) {
    const PluginInfo::Provided* provided = plugin.find(kind == ExportKind::Mesh ? "mesh writer" : "animation writer");
    if (provided == nullptr) continue;
    for (const auto& e : provided->extensions) extensions.push_back(e == "(folder)" ? "" : e);
  }
  return extensions;
}

}  // namespace

std::vector<ExportFormat> export_formats(ExportKind kind) {
  std::vector<std::string> extensions = handled(kind);
  std::vector<ExportFormat> formats;
  for (const Known& known : kKnown) {
    const auto it = std::find(extensions.begin(), extensions.end(), known.extension);
    if (it == extensions.end()) continue;
    formats.push_back({QObject::tr(known.label), QString::fromUtf8(known.extension)});
    extensions.erase(it);
  }
  std::sort(extensions.begin(), extensions.end());
  extensions.erase(std::unique(extensions.begin(), extensions.end()), extensions.end());
  for (const auto& e : extensions)
    formats.push_back({QObject::tr("%1 (plugin)").arg(QString::fromStdString(e)), QString::fromStdString(e)});
  return formats;
}

ExportOptions to_export_options(const ExportChoices& choices, const std::string& data_units,
                                const Eigen::VectorXi& representative, const std::string& name, UpDirection data_up) {
  ExportOptions options;
  options.up = choices.up;
  if (choices.units) options.scale = parse_export_scale("scale", *choices.units, data_units);
  options.frames_per_second = choices.frames_per_second;
  options.encoding = choices.encoding;
  options.max_morph_targets = choices.max_morph_targets;
  options.representative = representative;
  options.name = name;
  options.data_up = data_up;
  return options;
}

QString with_extension(const QString& path, const ExportFormat& format) {
  if (format.extension.isEmpty() || path.endsWith(format.extension, Qt::CaseInsensitive)) return path;
  return path + format.extension;
}

}  // namespace demea::studio
