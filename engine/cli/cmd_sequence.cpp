// demea interpolate / demea transfer: latent-space sequences (paper Sec. 5.3) written as one
// animated glTF file or as numbered mesh files.
#include <iostream>

#include "command.hpp"
#include "demea/error.hpp"
#include "demea/latent_ops.hpp"
#include "demea/mesh_io.hpp"
#include "demea/model.hpp"
#include "demea/sequence_io.hpp"

namespace demea::cli {
namespace {

const char* kInterpolateUsage =
    "interpolate FILE.demea --from MESH --to MESH [--frames N] [--fps F] --out OUT.glb|FOLDER";
const char* kTransferUsage =
    "transfer FILE.demea SOURCE_MESH... --target MESH [--fps F] --out OUT.glb|FOLDER";

Latent encode_file(const Model& model, const std::string& path) {
  return model.encode(load_mesh(path, template_vertex_order()).V);
}

void write_sequence(const Model& model, const std::vector<Latent>& latents, const std::string& out,
                    const std::string& stem, double fps) {
  const auto frames = model.decode_batch(latents);
  const auto paths = save_sequence(out, stem, frames, model.mesh_template().mesh.F, model.info().units, fps);
  std::cout << "wrote " << frames.size() << " frames to " << (paths.size() == 1 ? paths[0] : out) << "\n";
}

int run_interpolate(const Args& args) {
  ArgParser parser(args, kInterpolateUsage);
  const std::string from = parser.option("--from"), to = parser.option("--to"), out = parser.option("--out");
  const int frames = parser.int_option("--frames", 6);
  const double fps = parser.double_option("--fps", 30);
  const auto positional = parser.positionals();
  if (positional.size() != 1 || from.empty() || to.empty() || out.empty())
    throw Error("usage: demea " + std::string(kInterpolateUsage));
  if (frames < 2) throw Error("--frames must be at least 2");
  const auto model = Model::load(positional[0]);
  const auto latents = interpolate_latents(encode_file(*model, from), encode_file(*model, to), frames);
  write_sequence(*model, latents, out, "interpolation", fps);
  return 0;
}

int run_transfer(const Args& args) {
  ArgParser parser(args, kTransferUsage);
  const std::string target = parser.option("--target"), out = parser.option("--out");
  const double fps = parser.double_option("--fps", 30);
  const auto positional = parser.positionals();
  if (positional.size() < 2 || target.empty() || out.empty())
    throw Error("usage: demea " + std::string(kTransferUsage));
  const auto model = Model::load(positional[0]);
  std::vector<Latent> source_latents;
  for (size_t i = 1; i < positional.size(); ++i) source_latents.push_back(encode_file(*model, positional[i]));
  write_sequence(*model, transfer_latents(source_latents, encode_file(*model, target)), out, "transfer", fps);
  return 0;
}

static Registrar interpolate_reg({"interpolate", kInterpolateUsage,
                                  "decode the latent interpolation between two meshes", run_interpolate});
static Registrar transfer_reg({"transfer", kTransferUsage,
                               "transfer a source sequence's deformation onto a target identity", run_transfer});

}  // namespace
}  // namespace demea::cli
