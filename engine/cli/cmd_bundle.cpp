// demea bundle inspect: what a .demea bundle holds; demea bundle share: a copy naming no local folder.
#include <iostream>

#include "command.hpp"
#include "demea/core/error.hpp"
#include "demea/nn/model.hpp"

namespace demea::cli {
namespace {

const char* kUsage = "bundle inspect FILE.demea [--json]";

int run_inspect(const Args& args) {
  ArgParser parser(args, kUsage);
  const bool json = parser.flag("--json");
  const auto positional = parser.positionals();
  if (positional.size() != 1) throw Error("usage: demea " + std::string(kUsage));
  const auto model = Model::load(positional[0]);
  const BundleInfo& info = model->info();
  nlohmann::json j = {{"format_version", info.format_version}, {"model", info.model},
                      {"variant", info.variant},               {"conv", info.conv},
                      {"latent", info.latent},                 {"units", info.units},
                      {"architecture", info.architecture},     {"hyper_parameters", info.hyper_parameters},
                      {"normalisation", info.normalisation},   {"dataset", info.dataset},
                      {"test_errors", info.test_errors},       {"epochs_trained", info.training_curve.size()},
                      {"template", template_summary(model->mesh_template())}};
  if (!info.image_encoder.is_null()) j["image_encoder"] = info.image_encoder;
  // Each graph node's template vertex and canonical position, so handle files can be written.
  const EDGraph& graph = model->mesh_template().graph;
  nlohmann::json positions = nlohmann::json::array();
  for (int l = 0; l < graph.num_nodes(); ++l)
    positions.push_back({graph.positions(l, 0), graph.positions(l, 1), graph.positions(l, 2)});
  j["graph_vertex_indices"] = std::vector<int>(graph.node_vertex.data(), graph.node_vertex.data() + graph.num_nodes());
  j["graph_positions"] = positions;
  j["latent_stats"] = {{"mean", model->latent_stats().mean}, {"std", model->latent_stats().std},
                       {"min", model->latent_stats().min},   {"max", model->latent_stats().max}};
  if (json) {
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << positional[0] << ": " << info.model << (info.variant.empty() ? "" : "/" + info.variant) << ", "
            << info.conv << " convolutions, latent " << info.latent << ", units " << info.units << "\n"
            << "  template   " << j["template"].dump() << "\n"
            << "  trained    " << info.training_curve.size() << " epochs, " << info.hyper_parameters.dump() << "\n"
            << "  test error " << info.test_errors.dump() << "\n"
            << "  dataset    " << info.dataset.dump() << "\n";
  if (!info.image_encoder.is_null()) {
    const auto& e = info.image_encoder;
    std::cout << "  image encoder " << e.value("backbone", "?") << " width " << e.value("width", 64) << ", " << e.value("modality", "?") << " "
              << e.value("size", 0) << "x" << e.value("size", 0) << ", " << e.value("training_curve", nlohmann::json::array()).size()
              << " epochs, test error " << e.value("test_errors", nlohmann::json::object()).dump() << "\n";
  }
  return 0;
}

static Registrar reg({"bundle inspect", kUsage, "show the architecture, training and errors stored in a bundle", run_inspect,
     {{"FILE.demea", "", "", "A model bundle"}},
     {{"--json", "", "", "Print one JSON object instead of text"}},
     "demea bundle inspect /usr/share/demea/models/hand-demea-8.demea"});

const char* kShareUsage = "bundle share FILE.demea --out SHARED.demea";

int run_share(const Args& args) {
  ArgParser parser(args, kShareUsage);
  const std::string out = parser.option("--out");
  const auto positional = parser.positionals();
  if (positional.size() != 1 || out.empty()) throw Error("usage: demea " + std::string(kShareUsage));
  const auto changed = share_bundle(positional[0], out);
  std::cout << out << ": " << changed.size() << (changed.size() == 1 ? " path" : " paths") << " of this machine replaced by their names";
  for (const auto& pointer : changed) std::cout << (pointer == changed.front() ? " (" : ", ") << pointer;
  std::cout << (changed.empty() ? "" : ")") << "\n";
  return 0;
}

static Registrar share_reg({"bundle share", kShareUsage,
     "copy a bundle for others: every absolute path in its metadata (dataset folder, template, image set) becomes its name",
     run_share,
     {{"FILE.demea", "", "", "A model bundle"}},
     {{"--out", "SHARED.demea", "", "Where the copy goes (may be FILE.demea itself; written atomically)"}},
     "demea bundle share m.demea --out m-shared.demea"});

}  // namespace
}  // namespace demea::cli
