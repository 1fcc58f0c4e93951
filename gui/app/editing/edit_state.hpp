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
#include "editing/edit_snapshot.hpp"

namespace demea::studio {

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
