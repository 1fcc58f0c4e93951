// demea export: a decoded latent code written in an artist's mesh format, with axis and scale.
#include <iostream>

#include "command.hpp"
#include "demea/core/error.hpp"
#include "demea/io/export.hpp"
#include "demea/nn/model.hpp"
#include "export_args.hpp"

namespace demea::cli {
namespace {

const char* kExportUsage = "export FILE.demea --latent v1,v2,... --out MESH [--up y|z] [--scale S]";

int run_export(const Args& args) {
  ArgParser parser(args, kExportUsage);
  const std::string latent_text = parser.option("--latent"), out = parser.option("--out");
  const ExportArgs export_args(parser, false);
  const auto positional = parser.positionals();
  if (positional.size() != 1 || latent_text.empty() || out.empty()) throw Error("usage: demea " + std::string(kExportUsage));
  const auto model = Model::load(positional[0]);
  const ExportOptions options = export_args.for_model(*model);
  const TriMesh mesh{model->decode(parse_float_list("--latent", latent_text)), model->mesh_template().mesh.F};
  export_mesh(out, mesh, model->info().units, options);
  std::cout << "wrote " << out << " (" << mesh.num_vertices() << " vertices, " << mesh.num_faces() << " triangles)\n";
  return 0;
}

std::vector<HelpOption> export_options_help() {
  std::vector<HelpOption> help = {
      {"--latent", "v1,v2,...", "required", "Latent code, as many numbers as the latent size"},
      {"--out", "MESH", "required", "Mesh to write: .obj .ply .stl .glb .gltf .fbx .dae, or a plugin's extension"}};
  for (auto& option : export_option_help(false)) help.push_back(std::move(option));
  return help;
}

static Registrar export_reg({"export", kExportUsage,
                             "decode a latent code and write it for Blender, game engines or printers", run_export,
                             {{"FILE.demea", "", "", "A model bundle"}},
                             export_options_help(),
                             "demea export hand-demea-8.demea --latent 0,0,0,0,0,0,0,0 --out hand.fbx --scale cm"});

}  // namespace
}  // namespace demea::cli
