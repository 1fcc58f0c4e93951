#include "demea/reconstruct/body_normalisation.hpp"

#include "demea/core/error.hpp"

namespace demea {

namespace {

Eigen::RowVector3d centroid(const Vertices& V, const std::vector<int>& region) {
  Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
  for (int v : region) sum += V.row(v);
  return sum / static_cast<double>(region.size());
}

}  // namespace

SpineLandmarks spine_landmarks(const Dataset& data) {
  const auto& regions = data.meta().regions;
  const auto top = regions.find("spine_top"), bottom = regions.find("spine_bottom");
  if (top == regions.end() || bottom == regions.end() || top->second.empty() || bottom->second.empty())
    throw Error(data.dir(), "has no regions spine_top and spine_bottom in meta.json, which S.6's body normalisation "
                            "needs (demea data body writes them)");
  SpineLandmarks spine{top->second, bottom->second, 0};
  const int vertices = data.template_mesh().num_vertices();
  for (const auto* region : {&spine.top, &spine.bottom})
    for (int v : *region)
      if (v < 0 || v >= vertices) throw Error(data.dir(), "a spine region names vertex " + std::to_string(v) + ", which the template lacks");
  spine.template_length = spine_length(data.template_mesh().V, spine);
  if (!(spine.template_length > 0)) throw Error(data.dir(), "the template's spine (spine_top to spine_bottom) has no length");
  return spine;
}

double spine_length(const Vertices& V, const SpineLandmarks& spine) {
  return (centroid(V, spine.top) - centroid(V, spine.bottom)).norm();
}

Vertices normalise_body(const Vertices& V, const SpineLandmarks& spine) {
  const double length = spine_length(V, spine);
  if (!(length > 0)) throw Error("a body mesh's spine (spine_top to spine_bottom) has no length");
  const Eigen::RowVector3d mean = V.colwise().mean();
  return (V.rowwise() - mean) * (spine.template_length / length);
}

}  // namespace demea
