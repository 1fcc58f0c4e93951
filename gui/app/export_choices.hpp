#pragma once
// What Studio's export dialogs offer, without widgets: the formats the engine's registered writers
// handle (built-in and plugins), and the user's axis/scale/animation choices as ExportOptions.
#include <QString>
#include <optional>
#include <string>
#include <vector>

#include "demea/io/export_options.hpp"

namespace demea::studio {

enum class ExportKind { Mesh, Animation };

struct ExportFormat {
  QString label;      // "FBX (Autodesk, Unity, Unreal)"
  QString extension;  // ".fbx"; empty for a folder of numbered OBJ frames
};

// Every format a registered writer of `kind` handles, known formats first in a fixed order, then
// plugins' extensions.
std::vector<ExportFormat> export_formats(ExportKind kind);

// The axis and unit choices of the dialogs; nullopt members mean "the format's convention".
struct ExportChoices {
  std::optional<UpAxis> up;
  std::optional<std::string> units;  // "m", "cm", "mm": convert the model's units to these
  double frames_per_second = 30;
  AnimationEncoding encoding = AnimationEncoding::Auto;
  int max_morph_targets = kDefaultMaxMorphTargets;  // glTF: targets a client plays (demea export --max-targets)
};

// ExportOptions for a model in `data_units` with the template's seam map `representative`, whose
// data points up along `data_up` (BundleInfo::up).
ExportOptions to_export_options(const ExportChoices& choices, const std::string& data_units,
                                const Eigen::VectorXi& representative, const std::string& name, UpDirection data_up);

// `path` with `format`'s extension appended when it has another one (folders are left alone).
QString with_extension(const QString& path, const ExportFormat& format);

}  // namespace demea::studio
