// demea encode / demea decode: between meshes and latent codes of a bundle.
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "demea/core/error.hpp"
#include "demea/io/gltf.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/nn/model.hpp"

namespace demea::cli {
namespace {

const char* kEncodeUsage = "encode FILE.demea MESH";
const char* kDecodeUsage = "decode FILE.demea --latent v1,v2,... --out MESH (.obj, .ply, or .glb in metres)";

int run_encode(const Args& args) {
  ArgParser parser(args, kEncodeUsage);
  const auto positional = parser.positionals();
  if (positional.size() != 2) throw Error("usage: demea " + std::string(kEncodeUsage));
  const auto model = Model::load(positional[0]);
  const TriMesh mesh = load_mesh(positional[1], template_vertex_order());
  const auto latent = model->encode(mesh.V);
  std::cout << std::setprecision(9);
  for (size_t i = 0; i < latent.size(); ++i) std::cout << (i ? "," : "") << latent[i];
  std::cout << "\n";
  return 0;
}

int run_decode(const Args& args) {
  ArgParser parser(args, kDecodeUsage);
  const std::string latent_text = parser.option("--latent"), out = parser.option("--out");
  const auto positional = parser.positionals();
  if (positional.size() != 1 || latent_text.empty() || out.empty()) throw Error("usage: demea " + std::string(kDecodeUsage));
  const auto model = Model::load(positional[0]);
  TriMesh mesh;
  mesh.V = model->decode(parse_float_list("--latent", latent_text));
  mesh.F = model->mesh_template().mesh.F;
  save_mesh_in_units(out, mesh, model->info().units);
  std::cout << "wrote " << out << " (" << mesh.num_vertices() << " vertices)\n";
  return 0;
}

static Registrar encode_reg({"encode", kEncodeUsage, "print the latent code of a mesh", run_encode,
     {{"FILE.demea", "", "", "A model bundle"},
     {"MESH", "", "", "A mesh with the template's topology"}},
     {},
     "demea encode hand-demea-8.demea pose.obj"});
static Registrar decode_reg({"decode", kDecodeUsage, "decode a latent code to a mesh", run_decode,
     {{"FILE.demea", "", "", "A model bundle"}},
     {{"--latent", "v1,v2,...", "required", "Latent code, as many numbers as the latent size"},
     {"--out", "MESH", "required", "Mesh to write: .obj, .ply, or .glb (in metres)"}},
     "demea decode hand-demea-8.demea --latent 0,0,0,0,0,0,0,0 --out mean.obj"});

}  // namespace
}  // namespace demea::cli
