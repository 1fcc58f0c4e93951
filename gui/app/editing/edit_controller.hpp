#pragma once
// EditController: turns the view's gestures, the latent sliders and the solver panel into edits.
// It owns the edit state (the one source of truth for the pose, handles, pins and solver), the
// undo stack and the solve worker, and it decides what the view shows: every mesh it draws comes
// with the graph of the very same pose. Needs the engine's model library.
#include <QObject>
#include <QUndoStack>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "editing/edit_state.hpp"
#include "workers/solve_worker.hpp"

namespace demea::studio {

class LatentPanel;
class MeshView;
class ModelSession;
class SolverPanel;

class EditController : public QObject {
  Q_OBJECT
 public:
  EditController(MeshView* view, LatentPanel* latent, SolverPanel* solver, QObject* parent = nullptr);
  ~EditController() override;

  // A new model (or none): resets the edit to the model's mean latent and clears the undo stack.
  void setSession(std::shared_ptr<const ModelSession> session);
  bool active() const { return static_cast<bool>(session_); }

  EditState& state() { return state_; }
  const EditState& state() const { return state_; }
  QUndoStack* undoStack() { return &undo_; }
  SolveWorker* solveWorker() const { return worker_.get(); }

  // A decoded slider latent from the decode worker: drawn, with its own graph, only if it is still
  // the pose being edited (a later solve or undo wins). Returns whether it was drawn.
  bool showDecoded(const Vertices& vertices, const std::vector<float>& latent);
  // The graph became visible: draws the graph of the pose on screen (slider frames skip it while
  // the graph is hidden, as it costs a pass through the network).
  void graphShown();
  // The graph nodes on screen and the pose they belong to.
  const Vertices& shownNodes() const { return shown_.nodes; }
  const Pose& shownPose() const { return shown_.pose; }
  const PoseUpdate& lastSolve() const { return last_solve_; }
  // A dataset's true mesh in place of the model's pose (the Test set panel with the reconstruction
  // off): the edit keeps its pose and the view shows the truth until the model draws again.
  void showTruth(const Vertices& truth);
  bool showsTruth() const { return shows_truth_; }
  const Vertices& shownTruth() const { return truth_; }
  // True while a drag or its solve is not finished and committed.
  bool busy() const;

  // A latent set from outside the editing gestures (a test sample's reconstruction): one undo step.
  void adoptLatent(const std::vector<float>& latent, const QString& step_name);

  // A pose from the timeline: becomes the pose being edited, with no undo step.
  void showTimelinePose(const Pose& pose);

  // Replaces the whole edit (a restored session): no undo step, the stack's clean state moves here.
  void loadSnapshot(const EditSnapshot& snapshot);
  // Whether the model decodes `pose` to finite coordinates (a latent of 3e38 does not).
  bool decodesFinite(const Pose& pose) const;
  // Why this model cannot show `snapshot` (its pose does not decode to finite coordinates, a pin or
  // handle names a node its graph does not have); empty when it can.
  std::string unusableReason(const EditSnapshot& snapshot) const;
  // Shows `snapshot` as the edit (state, panels, view) without touching the undo stack.
  void showSnapshot(const EditSnapshot& snapshot) { apply(snapshot); }
  // An undo step of this controller from `before` to `after`, for an undo history rebuilt from an
  // autosave; its first redo does nothing, like every pushed step.
  QUndoCommand* restoredStep(const QString& text, EditSnapshot before, EditSnapshot after);

  // The steps of the edit history as an animation: the pose before the first step, then the pose
  // after each step up to the current one (undone steps are left out, and steps that did not move
  // the pose, such as pins or keyframes, add no frame).
  std::vector<Pose> historyPoses() const;

  // The editing actions (the panel's buttons, menu actions and tests).
  void pinSelected();
  void unpinSelected();
  void clearHandles();
  void reencode();
  void cancelSolve();
  void setSolver(const SolverSettings& settings);

 signals:
  void meshShown();  // the view shows a new mesh (the heatmap refreshes)
  void failed(const QString& title, const QString& message);
  void edited();     // any change of the edit state (autosave, keyframes)

 private:
  void onNodePressed(int node, bool additive);
  void onBoxSelected(const std::vector<int>& nodes, bool additive);
  void onDragStarted(int node);
  void onDragMoved(const Eigen::Vector3d& offset);
  void onDragFinished();
  void onUpdate(const PoseUpdate& update);
  void onLatentEdited(const std::vector<float>& latent);
  void onSliderGestureFinished();
  void commitDrag();
  // Ends a drag whose solve is still running, on what it last showed (one undo step), before a pose
  // from elsewhere (a slider, a test sample, the timeline) takes over: else the drag committed its
  // pose later, under that pose's view (--monkey 10000 seed 2, action 3784: a test sample shown
  // while a drag finished, then Cancel). The caller displays the pose that follows.
  void endDrag();
  void push(const QString& text, const EditSnapshot& before);
  void apply(const EditSnapshot& snapshot);  // undo/redo: state, panels, view
  void display(const Pose& pose);            // evaluates a pose on the worker and shows it
  void showLatentInPanel(const std::vector<float>& latent);
  void refreshMarkers();
  void reportSolve(const PoseUpdate& update);
  // Finds the symmetry for the solver settings' mirror choice when it changed, and shows it.
  void updateSymmetry();
  // The nodes plus their mirror counterparts (the nodes alone without symmetry).
  std::vector<int> withCounterparts(const std::set<int>& nodes) const;

  MeshView* view_;
  LatentPanel* latent_;
  SolverPanel* solver_panel_;
  std::shared_ptr<const ModelSession> session_;
  std::unique_ptr<SolveWorker> worker_;
  EditState state_;
  QUndoStack undo_;
  PoseUpdate shown_;       // what the view shows
  PoseUpdate last_solve_;  // the last solve result that was shown
  bool shows_truth_ = false;  // the view shows truth_, a dataset's mesh, not shown_.pose (showTruth)
  Vertices truth_;
  bool nodes_stale_ = false;  // shown_.nodes lag behind shown_.pose (graph hidden)
  long long first_valid_request_ = 0;  // older worker results are stale
  // The drag in progress.
  long long gesture_ = 0, last_drag_request_ = 0;
  bool dragging_ = false, drag_finishing_ = false;
  std::map<int, Eigen::Vector3d> drag_start_, drag_targets_;
  std::set<int> drag_mirrored_;  // nodes of drag_start_ that follow a counterpart's mirrored drag
  // Symmetric editing: the symmetry for mirror_choice_ (none found, or mirroring off).
  std::optional<edit::MirrorChoice> mirror_choice_;
  bool symmetry_computed_ = false;
  std::optional<edit::Symmetry> symmetry_;
  EditSnapshot drag_before_;
  // A slider gesture in progress.
  bool slider_gesture_ = false;
  EditSnapshot slider_before_;
};

}  // namespace demea::studio
