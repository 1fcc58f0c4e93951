#pragma once
// The values one undo step restores and a session file stores: the pose, the handles, the pins
// and the solver settings. Plain values with no Qt in them, so that session files (and their
// fuzzer) build without the widgets.
#include <map>
#include <optional>
#include <vector>

#include "demea/edit/learned.hpp"
#include "demea/edit/node_transforms.hpp"
#include "demea/edit/symmetry.hpp"

namespace demea::studio {

// A pose: the latent code and, after a free-ED or hybrid solve, per-node transforms applied to the
// mesh the latent decodes to (none: the decoded mesh as it is).
struct Pose {
  std::vector<float> latent;
  std::optional<edit::NodeTransforms> ed;
  bool operator==(const Pose& other) const;
  bool operator!=(const Pose& other) const { return !(*this == other); }
};

struct SolverSettings {
  edit::SolverKind kind = edit::SolverKind::Learned;
  double prior_weight = edit::kDefaultPriorWeight;
  // Symmetric editing: drags and pins are mirrored to the counterpart nodes across this plane.
  std::optional<edit::MirrorChoice> mirror;
  bool operator==(const SolverSettings& other) const {
    return kind == other.kind && prior_weight == other.prior_weight && mirror == other.mirror;
  }
};

// Everything one undo step restores.
struct EditSnapshot {
  Pose pose;
  std::map<int, Eigen::Vector3d> handles;  // node -> target
  std::map<int, Eigen::Vector3d> pins;     // node -> the position it holds
  SolverSettings solver;
  bool operator==(const EditSnapshot& other) const;
  bool operator!=(const EditSnapshot& other) const { return !(*this == other); }
};

}  // namespace demea::studio
