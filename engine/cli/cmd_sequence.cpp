// demea interpolate / demea transfer: latent-space sequences (paper Sec. 5.3) written as one
// animated glTF file, a PC2 or MDD point cache with its base mesh, or numbered mesh files.
#include <iostream>

#include "command.hpp"
#include "demea/core/error.hpp"
#include "demea/core/latent_ops.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/nn/model.hpp"
#include "demea/io/export.hpp"
#include "export_args.hpp"

namespace demea::cli {
namespace {

const char* kInterpolateUsage =
    "interpolate FILE.demea --from MESH --to MESH [--frames N] [--fps F] [--up y|z] [--scale S] "
    "--out OUT.glb|OUT.gltf|OUT.pc2|OUT.mdd|FOLDER";
const char* kTransferUsage =
    "transfer FILE.demea SOURCE_MESH... --target MESH [--fps F] [--up y|z] [--scale S] "
    "--out OUT.glb|OUT.gltf|OUT.pc2|OUT.mdd|FOLDER";

const char* kOutHelp =
    "An animated glTF, a PC2 or MDD point cache (the base mesh is written beside it as .obj), or a folder of "
    "numbered OBJ frames";

std::vector<HelpOption> with_export_options(std::vector<HelpOption> own) {
  const auto shared = export_option_help(true);
  own.insert(own.end(), shared.begin(), shared.end());
  return own;
}

Latent encode_file(const Model& model, const std::string& path) {
  return model.encode(load_mesh(path, template_vertex_order()).V);
}

// Decodes the latents and writes them with export_animation; prints every file written but frames.
void write_sequence(const Model& model, const std::vector<Latent>& latents, const std::string& out,
                    const std::string& stem, const ExportArgs& export_args) {
  const auto frames = model.decode_batch(latents);
  ExportOptions options = export_args.for_model(model);
  options.name = stem;
  const auto paths = export_animation(out, frames, model.mesh_template().mesh.F, model.info().units, options);
  const bool folder = paths.size() == frames.size() && paths.size() > 1 && paths[0] != out;
  std::string written = folder ? out : paths[0];
  for (size_t i = 1; !folder && i < paths.size(); ++i) written += " and " + paths[i];
  std::cout << "wrote " << frames.size() << " frames to " << written << "\n";
}

int run_interpolate(const Args& args) {
  ArgParser parser(args, kInterpolateUsage);
  const std::string from = parser.option("--from"), to = parser.option("--to"), out = parser.option("--out");
  const int frames = parser.int_option("--frames", 6);
  const ExportArgs export_args(parser, true);
  const auto positional = parser.positionals();
  if (positional.size() != 1 || from.empty() || to.empty() || out.empty())
    throw Error("usage: demea " + std::string(kInterpolateUsage));
  if (frames < 2) throw Error("--frames must be at least 2");
  const auto model = Model::load(positional[0]);
  const auto latents = interpolate_latents(encode_file(*model, from), encode_file(*model, to), frames);
  write_sequence(*model, latents, out, "interpolation", export_args);
  return 0;
}

int run_transfer(const Args& args) {
  ArgParser parser(args, kTransferUsage);
  const std::string target = parser.option("--target"), out = parser.option("--out");
  const ExportArgs export_args(parser, true);
  const auto positional = parser.positionals();
  if (positional.size() < 2 || target.empty() || out.empty())
    throw Error("usage: demea " + std::string(kTransferUsage));
  const auto model = Model::load(positional[0]);
  std::vector<Latent> source_latents;
  for (size_t i = 1; i < positional.size(); ++i) source_latents.push_back(encode_file(*model, positional[i]));
  write_sequence(*model, transfer_latents(source_latents, encode_file(*model, target)), out, "transfer", export_args);
  return 0;
}

static Registrar interpolate_reg({"interpolate", kInterpolateUsage,
                                  "decode the latent interpolation between two meshes", run_interpolate,
     {{"FILE.demea", "", "", "A model bundle"}},
     with_export_options({{"--from", "MESH", "required", "First mesh (template topology)"},
     {"--to", "MESH", "required", "Last mesh (template topology)"},
     {"--frames", "N", "6", "Frames, both ends included"},
     {"--out", "OUT.glb|OUT.gltf|OUT.pc2|OUT.mdd|FOLDER", "required", kOutHelp}}),
     "demea interpolate hand-demea-8.demea --from open.obj --to fist.obj --frames 30 --out open-to-fist.glb"});
static Registrar transfer_reg({"transfer", kTransferUsage,
                               "transfer a source sequence's deformation onto a target identity", run_transfer,
     {{"FILE.demea", "", "", "A model bundle"},
     {"SOURCE_MESH...", "", "", "The source sequence, one mesh per frame"}},
     with_export_options({{"--target", "MESH", "required", "A mesh of the target identity"},
     {"--out", "OUT.glb|OUT.gltf|OUT.pc2|OUT.mdd|FOLDER", "required", kOutHelp}}),
     "demea transfer hand-demea-8.demea frames/*.obj --target other-hand.obj --out transferred.glb"});

}  // namespace
}  // namespace demea::cli
