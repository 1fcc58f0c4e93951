#include "export_args.hpp"

#include "demea/core/error.hpp"
#include "demea/nn/model.hpp"

namespace demea::cli {

ExportArgs::ExportArgs(ArgParser& parser, bool with_animation) : scale_(parser.option("--scale")) {
  const std::string up = parser.option("--up");
  if (!up.empty()) options_.up = parse_up_axis("--up", up);
  if (with_animation) {
    options_.frames_per_second = parser.double_option("--fps", 30);
    if (!(options_.frames_per_second > 0)) throw Error("--fps must be positive");
    options_.encoding = parse_animation_encoding("--encoding", parser.option("--encoding", "auto"));
    options_.max_morph_targets = parser.int_option("--max-targets", kDefaultMaxMorphTargets);
    if (options_.max_morph_targets < 1) throw Error("--max-targets must be at least 1");
  }
}

ExportOptions ExportArgs::for_model(const Model& model) const {
  ExportOptions options = options_;
  if (!scale_.empty()) options.scale = parse_export_scale("--scale", scale_, model.info().units);
  options.representative = model.mesh_template().representative;
  options.data_up = model.info().up;
  return options;
}

std::vector<HelpOption> export_option_help(bool with_animation) {
  std::vector<HelpOption> help = {
      {"--up", "y|z", "the format's", "Up axis of the file: y (glTF, FBX, DAE, OBJ, PLY) or z (Blender caches, STL)"},
      {"--scale", "S|m|cm|mm", "the format's", "File units per model unit, or the units to convert to (glTF: m)"}};
  if (with_animation) {
    help.push_back({"--fps", "F", "30", "Frame rate of the animation"});
    help.push_back({"--encoding", "auto|targets|baked", "auto",
                    "glTF: one morph target per frame, or baked keyframes (auto: targets up to --max-targets)"});
    help.push_back({"--max-targets", "N", std::to_string(kDefaultMaxMorphTargets), "glTF: most morph targets"});
  }
  return help;
}

}  // namespace demea::cli
