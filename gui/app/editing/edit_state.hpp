#pragma once
// EditState: what the artist has asked of the current pose, with no widget and no solver in it.
// The pose (latent plus free-ED transforms on top of its decoded mesh), the handles (nodes pulled
// to targets), the pins (nodes held where they were when pinned), the solver settings and the
// selection. Undo snapshots and session files are made of EditSnapshot; the view draws from it.
#include <QObject>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "demea/edit/handles.hpp"
#include "demea/edit/learned.hpp"
#include "demea/edit/symmetry.hpp"
#include "demea/edit/node_transforms.hpp"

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

enum class SelectionMode {
  Replace,  // the given nodes become the selection
  Add,      // the given nodes join it (Shift)
};

class EditState : public QObject {
  Q_OBJECT
 public:
  explicit EditState(QObject* parent = nullptr);

  const EditSnapshot& snapshot() const { return current_; }
  void restore(const EditSnapshot& snapshot);  // emits changed() when anything differs
  void reset(const std::vector<float>& latent);  // a new model: its latent, nothing else

  const Pose& pose() const { return current_.pose; }
  void setPose(Pose pose);
  const std::map<int, Eigen::Vector3d>& handles() const { return current_.handles; }
  const std::map<int, Eigen::Vector3d>& pins() const { return current_.pins; }
  const SolverSettings& solver() const { return current_.solver; }
  void setSolver(const SolverSettings& settings);

  // Handles and pins as the engine's solvers take them (pins with their held positions).
  std::vector<edit::Handle> constraints() const;
  // The constraints with the given nodes pulled to the given targets (a drag in progress); a
  // pinned node that is dragged becomes a handle.
  std::vector<edit::Handle> constraintsWith(const std::map<int, Eigen::Vector3d>& dragged) const;
  void setHandleTargets(const std::map<int, Eigen::Vector3d>& targets);  // adds or moves handles
  void clearHandles();

  // Pins every selected node at its row of node_positions (the graph on screen); a handle on a
  // node that gets pinned is replaced by the pin. Nodes outside node_positions are skipped.
  void pinSelected(const Vertices& node_positions);
  void unpinSelected();

  const std::set<int>& selection() const { return selection_; }
  void select(const std::vector<int>& nodes, SelectionMode mode);
  void toggleSelected(int node);
  void clearSelection();

 signals:
  void changed();           // pose, handles, pins or solver settings
  void selectionChanged();

 private:
  EditSnapshot current_;
  std::set<int> selection_;
};

}  // namespace demea::studio
