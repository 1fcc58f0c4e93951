// libFuzzer target: a whole .demea bundle as `demea bundle inspect`, `demea decode` and Studio open
// it: Model::load (safetensors, metadata, architecture, template, normalisation, latent
// statistics, weights, the network built from them) and one decode of the latent mean, the first
// thing every program does with a bundle it opened.
#include "demea/nn/model.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static demea::fuzz::InputFile input(".demea");
  const std::string& path = input.write(data, size);
  demea::fuzz::expect_refusal_naming(path, [&] {
    const auto model = demea::Model::load(path);
    const demea::Vertices V = model->decode(model->latent_stats().mean);
    if (V.rows() != model->mesh_template().mesh.num_vertices()) std::abort();
  });
  return 0;
}
