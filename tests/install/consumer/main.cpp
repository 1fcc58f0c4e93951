// demea_consumer BUNDLE: loads a model through the installed libdemea and decodes its mean latent.
#include <iostream>
#include <vector>

#include "demea/core/error.hpp"
#include "demea/nn/model.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: demea_consumer BUNDLE\n";
    return 2;
  }
  try {
    const auto model = demea::Model::load(argv[1]);
    const demea::Vertices mean = model->decode(model->latent_stats().mean);
    std::cout << "demea " << DEMEA_VERSION << ": " << argv[1] << " latent " << model->latent_size() << ", decoded "
              << mean.rows() << " vertices\n";
    return mean.rows() == model->mesh_template().mesh.num_vertices() ? 0 : 1;
  } catch (const demea::Error& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
