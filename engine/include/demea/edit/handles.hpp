#pragma once
// What an artist asks of an edit: dragged handles and pinned nodes on the ED graph.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea::edit {

// The three solvers of issue 11. Parsed from text once, at the command line or UI edge.
enum class SolverKind {
  Learned,  // latent solve through the network, with a prior on the latent
  FreeED,   // per-node affine transforms (Sumner et al. 2007) on top of the decoded mesh
  Hybrid,   // learned first, then free ED on what remains
};

// "learned", "ed", "hybrid" -> the kind. Throws demea::Error naming the accepted words otherwise.
SolverKind parse_solver_kind(const std::string& text);
const char* solver_kind_name(SolverKind kind);  // inverse of parse_solver_kind

// One constraint on an ED-graph node (a mesh vertex for models without a graph): the node's
// deformed position g_l + t_l should be at target. A pin is a constraint whose target is where the
// node was when it was pinned; hold_pins fills those targets.
struct Handle {
  int node = 0;
  bool pin = false;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
};

// A handle pulling `node` to `target`, and a pin on `node` (its target set by hold_pins).
inline Handle target_handle(int node, const Eigen::Vector3d& target) { return {node, false, target}; }
inline Handle pin_handle(int node) { return {node, true, Eigen::Vector3d::Zero()}; }

// Sets the target of every pin to its node's row of current_positions (L x 3). Throws
// demea::Error if a pinned node is outside current_positions.
void hold_pins(std::vector<Handle>& handles, const Vertices& current_positions);

// Throws demea::Error(where, ...) if a node is outside [0, node_count), appears twice, or a
// target is not finite.
void validate_handles(const std::vector<Handle>& handles, int node_count, const std::string& where);

// Handles from JSON: a list of {"node": i, "target": [x, y, z]} and {"node": j, "pin": true}
// entries. Pins get a zero target until hold_pins. Throws demea::Error(where, ...) naming the
// entry on anything else (not a list, missing node, a target that is not three numbers, both a
// target and a pin, neither).
std::vector<Handle> handles_from_json(const nlohmann::json& j, const std::string& where);
// Reads and parses the file; a file that cannot be read or is not JSON throws demea::Error(path, ...).
std::vector<Handle> load_handles(const std::string& path);
// The same list back (pins without their held target, as they are written by hand).
nlohmann::json handles_to_json(const std::vector<Handle>& handles);

// Distances |positions(node) - target| over all handles and pins, in the positions' units.
struct HandleResidual {
  double max = 0.0, mean = 0.0;
};
HandleResidual handle_residual(const std::vector<Handle>& handles, const Vertices& positions);

}  // namespace demea::edit
