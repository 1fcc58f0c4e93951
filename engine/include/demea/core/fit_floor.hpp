#pragma once
// The fit floor: the best any decoder could do with a template's ED graph and skinning. A DEMEA
// decoder outputs one rotation and translation per node; here those are fitted to each target mesh
// directly, so whatever error remains is the graph's and the skinning's, not the network's.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "demea/edit/node_transforms.hpp"
#include "demea/template/template.hpp"

namespace demea {

struct FitFloorOptions {
  int samples = 64;  // target meshes used, evenly spread over what is given
  int iterations = 12;  // Levenberg-Marquardt steps at most (it stops earlier once converged)
};

struct FitFloor {
  int samples = 0;
  double mean_error = 0;           // mean per-vertex distance, the data's units
  double edge_change_p99 = 0;      // pooled over every edge of every sample (as demea eval)
  double normal_deviation_p95_deg = 0;
  double median_node_rotation_deg = 0;    // the fitted rotations' angles, over nodes and samples
  double median_global_rotation_deg = 0;  // the best rigid rotation template -> target (Procrustes)
};

// The node transforms that bring the template closest to `target` (template vertex order) in the
// least-squares sense through the EDL (demea::edit::apply_node_transforms): rotations start from
// a Procrustes fit of each node's skinned neighbourhood, translations from their least-squares
// solve; then Levenberg-Marquardt over all rotations and translations together (an increment is
// kept only when it lowers the error). Throws demea::Error when the target's vertex count differs
// from the template's.
edit::NodeTransforms best_node_transforms(const MeshTemplate& t, const Vertices& target, int iterations = 12);

// The floor over `targets` (a sample of training meshes): see FitFloor.
FitFloor fit_floor(const MeshTemplate& t, const std::vector<Vertices>& targets, const FitFloorOptions& options = {});

// Reads up to options.samples training meshes of the dataset in `data_dir`, evenly spread.
FitFloor fit_floor_on_dataset(const MeshTemplate& t, const std::string& data_dir, const FitFloorOptions& options = {});

// samples, mean_error, edge_change_p99, normal_deviation_p95_deg, median_node_rotation_deg,
// median_global_rotation_deg: what demea template --fit, eval and compare report.
nlohmann::json to_json(const FitFloor& floor);

}  // namespace demea
