#include "editing/edit_controller.hpp"

#include <QSignalBlocker>

#include "workers/async_task.hpp"
#include "demea/edit/editor.hpp"
#include "editing/edit_commands.hpp"
#include "panels/latent_panel.hpp"
#include "views/mesh_view.hpp"
#include "model_session.hpp"
#include "panels/solver_panel.hpp"

namespace demea::studio {

namespace {

QString nodes_text(size_t count) {
  return count == 1 ? QObject::tr("1 node") : QObject::tr("%1 nodes").arg(count);
}

}  // namespace

EditController::EditController(MeshView* view, LatentPanel* latent, SolverPanel* solver, QObject* parent)
    : QObject(parent), view_(view), latent_(latent), solver_panel_(solver) {
  connect(view_, &MeshView::nodePressed, this, &EditController::onNodePressed);
  connect(view_, &MeshView::nodesBoxSelected, this, &EditController::onBoxSelected);
  connect(view_, &MeshView::emptySpaceClicked, this, [this](bool additive) {
    if (!additive) state_.clearSelection();
  });
  connect(view_, &MeshView::selectionDragStarted, this, &EditController::onDragStarted);
  connect(view_, &MeshView::selectionDragMoved, this, &EditController::onDragMoved);
  connect(view_, &MeshView::selectionDragFinished, this, &EditController::onDragFinished);
  connect(latent_, &LatentPanel::latentChanged, this, &EditController::onLatentEdited);
  connect(latent_, &LatentPanel::sliderGestureStarted, this, [this] {
    slider_gesture_ = true;
    slider_before_ = state_.snapshot();
  });
  connect(latent_, &LatentPanel::sliderGestureFinished, this, &EditController::onSliderGestureFinished);
  connect(solver_panel_, &SolverPanel::settingsEdited, this, &EditController::setSolver);
  connect(solver_panel_, &SolverPanel::pinRequested, this, &EditController::pinSelected);
  connect(solver_panel_, &SolverPanel::unpinRequested, this, &EditController::unpinSelected);
  connect(solver_panel_, &SolverPanel::clearHandlesRequested, this, &EditController::clearHandles);
  connect(solver_panel_, &SolverPanel::reencodeRequested, this, &EditController::reencode);
  connect(solver_panel_, &SolverPanel::cancelRequested, this, &EditController::cancelSolve);
  connect(&state_, &EditState::selectionChanged, this, &EditController::refreshMarkers);
  connect(&state_, &EditState::changed, this, [this] {
    refreshMarkers();
    emit edited();
  });
}

EditController::~EditController() { worker_.reset(); }

void EditController::setSession(std::shared_ptr<const ModelSession> session) {
  worker_.reset();
  session_ = std::move(session);
  undo_.clear();
  dragging_ = drag_finishing_ = slider_gesture_ = false;
  shown_ = last_solve_ = PoseUpdate{};
  shows_truth_ = false;
  first_valid_request_ = 0;
  if (!session_) {
    state_.reset({});
    return;
  }
  worker_ = std::make_unique<SolveWorker>(session_);
  connect(worker_.get(), &SolveWorker::updated, this, &EditController::onUpdate);
  connect(worker_.get(), &SolveWorker::failed, this, [this](long long request, const QString& message) {
    if (request < first_valid_request_) return;
    solver_panel_->setSolving(false);
    if (drag_finishing_ && request == last_drag_request_) {  // the drag ends where it last was shown
      drag_finishing_ = false;
      state_.restore(drag_before_);
      display(state_.pose());
    }
    emit failed(tr("Solve failed"), message);
  });
  state_.reset(session_->meanLatent());
  solver_panel_->setSettings(state_.solver());
  symmetry_computed_ = false;
  updateSymmetry();
  shown_.pose = state_.pose();
  shown_.nodes = session_->hasGraph() ? session_->deformedNodes(state_.pose().latent) : Vertices(0, 3);
  refreshMarkers();
  undo_.setClean();
}

void EditController::showTruth(const Vertices& truth) {
  shows_truth_ = true;
  truth_ = truth;
  view_->setPositions(truth);
}

bool EditController::busy() const {
  return dragging_ || drag_finishing_ || (worker_ && worker_->busy());
}

bool EditController::showDecoded(const Vertices& vertices, const std::vector<float>& latent) {
  if (!session_) return false;
  if (state_.pose().ed || latent != state_.pose().latent || dragging_ || drag_finishing_) return false;
  shown_ = PoseUpdate{};
  shown_.pose.latent = latent;
  shown_.vertices = vertices;
  shows_truth_ = false;
  view_->setPositions(vertices);
  nodes_stale_ = true;
  if (view_->graphVisible()) graphShown();
  emit meshShown();
  return true;
}

void EditController::graphShown() {
  if (!session_ || !nodes_stale_) return;
  nodes_stale_ = false;
  shown_.nodes = session_->hasGraph() ? session_->deformedNodes(shown_.pose.latent) : Vertices(0, 3);
  if (session_->hasGraph()) view_->setGraph(shown_.nodes, session_->meshTemplate().graph.edges);
  refreshMarkers();
}

void EditController::onNodePressed(int node, bool additive) {
  if (!session_) return;
  if (additive) state_.toggleSelected(node);
  else if (!state_.selection().count(node)) state_.select({node}, SelectionMode::Replace);
}

void EditController::onBoxSelected(const std::vector<int>& nodes, bool additive) {
  if (!session_) return;
  state_.select(nodes, additive ? SelectionMode::Add : SelectionMode::Replace);
}

void EditController::onDragStarted(int node) {
  if (!session_ || !session_->hasGraph() || drag_finishing_) return;
  graphShown();
  if (!state_.selection().count(node)) state_.select({node}, SelectionMode::Add);
  dragging_ = true;
  ++gesture_;
  drag_before_ = state_.snapshot();
  drag_start_.clear();
  drag_mirrored_.clear();
  for (int l : withCounterparts(state_.selection())) {
    if (l < 0 || l >= shown_.nodes.rows()) continue;
    const auto handle = state_.handles().find(l);
    drag_start_[l] = handle != state_.handles().end() ? handle->second : Eigen::Vector3d(shown_.nodes.row(l).transpose());
    if (!state_.selection().count(l)) drag_mirrored_.insert(l);
  }
  drag_targets_ = drag_start_;
}

void EditController::onDragMoved(const Eigen::Vector3d& offset) {
  if (!dragging_) return;
  for (const auto& [node, start] : drag_start_)
    drag_targets_[node] = start + (drag_mirrored_.count(node) ? symmetry_->plane.reflect_direction(offset) : offset);
  SolveRequest request;
  request.gesture = gesture_;
  request.handles = state_.constraintsWith(drag_targets_);
  request.start = state_.pose();
  request.solver = state_.solver();
  last_drag_request_ = worker_->solve(std::move(request));
  solver_panel_->setSolving(true);
  refreshMarkers();
}

void EditController::onDragFinished() {
  if (!dragging_) return;
  dragging_ = false;
  drag_finishing_ = true;
  if (last_solve_.request == last_drag_request_ && (last_solve_.final || last_solve_.interrupted)) commitDrag();
}

void EditController::commitDrag() {
  drag_finishing_ = false;
  state_.setPose(last_solve_.pose);
  state_.setHandleTargets(drag_targets_);
  drag_targets_.clear();
  showLatentInPanel(state_.pose().latent);  // a slider moved while the drag finished shows the committed latent
  push(tr("Drag %1").arg(nodes_text(drag_start_.size())), drag_before_);
}

void EditController::onUpdate(const PoseUpdate& update) {
  if (update.request < first_valid_request_ || update.request < shown_.request) return;
  shown_ = update;
  nodes_stale_ = false;
  shows_truth_ = false;
  view_->setPositions(update.vertices);
  if (session_->hasGraph()) view_->setGraph(update.nodes, session_->meshTemplate().graph.edges);
  const bool is_solve = update.gesture != 0;
  if (is_solve) {
    last_solve_ = update;
    reportSolve(update);
  }
  refreshMarkers();
  emit meshShown();
  if (is_solve && (dragging_ || drag_finishing_)) showLatentInPanel(update.pose.latent);
  const bool done = update.final || update.interrupted;
  if (done && update.request == worker_->latestRequest()) solver_panel_->setSolving(false);
  if (is_solve && done && drag_finishing_ && update.request == last_drag_request_) commitDrag();
}

void EditController::reportSolve(const PoseUpdate& update) {
  const QString units = QString::fromStdString(session_->info().units);
  solver_panel_->setReport(tr("%1: residual max %2 %3, mean %4 %3; %5 iterations, %6 ms%7")
                               .arg(edit::solver_kind_name(state_.solver().kind))
                               .arg(update.residual_max, 0, 'g', 3).arg(units)
                               .arg(update.residual_mean, 0, 'g', 3).arg(update.iterations)
                               .arg(update.seconds * 1000, 0, 'f', 1)
                               .arg(update.final ? QString() : update.interrupted ? tr(" (stopped)") : tr(" …")));
}

void EditController::onLatentEdited(const std::vector<float>& latent) {
  if (!session_) return;
  endDrag();
  // A slider edit leaves the solve behind: results still in flight are stale.
  if (worker_) {
    worker_->cancel();
    first_valid_request_ = worker_->latestRequest() + 1;
  }
  const EditSnapshot before = state_.snapshot();
  state_.setPose(Pose{latent, std::nullopt});
  if (!slider_gesture_ && state_.snapshot() != before) push(tr("Change latent"), before);
}

void EditController::onSliderGestureFinished() {
  if (!slider_gesture_) return;
  slider_gesture_ = false;
  if (state_.snapshot() != slider_before_) push(tr("Slide latent"), slider_before_);
}

bool EditController::decodesFinite(const Pose& pose) const {
  if (!session_) return true;
  try {
    const PoseUpdate update = evaluate_pose(session_->model(), pose);
    return update.vertices.allFinite() && update.nodes.allFinite();
  } catch (const std::exception&) {
    return false;
  }
}

std::string EditController::unusableReason(const EditSnapshot& snapshot) const {
  if (!session_) return {};
  const int nodes = session_->hasGraph() ? static_cast<int>(session_->meshTemplate().graph.num_nodes()) : 0;
  for (const auto* marks : {&snapshot.pins, &snapshot.handles})
    for (const auto& [node, position] : *marks)
      if (node >= nodes)
        return (marks == &snapshot.pins ? "a pin on node " : "a handle on node ") + std::to_string(node) + ", the model's ED graph has " +
               std::to_string(nodes) + " nodes";
  if (!decodesFinite(snapshot.pose)) return "its latent decodes to a mesh with coordinates that are not finite";
  return {};
}

QUndoCommand* EditController::restoredStep(const QString& text, EditSnapshot before, EditSnapshot after) {
  return new EditStepCommand(text, std::move(before), std::move(after), [this](const EditSnapshot& s) { apply(s); });
}

void EditController::push(const QString& text, const EditSnapshot& before) {
  undo_.push(new EditStepCommand(text, before, state_.snapshot(), [this](const EditSnapshot& s) { apply(s); }));
}

void EditController::apply(const EditSnapshot& snapshot) {
  // While an evaluation is in flight the view is about to show its pose, not shown_.pose: an undo
  // and a redo in quick succession came back to the pose on screen, skipped the display, and the
  // undo's evaluation then drew its pose over the edit's (found by --monkey 10000 seed 2, action 3992).
  const bool pose_changed = snapshot.pose != shown_.pose || (worker_ && worker_->busy());
  state_.restore(snapshot);
  solver_panel_->setSettings(snapshot.solver);
  updateSymmetry();
  showLatentInPanel(snapshot.pose.latent);
  if (pose_changed) display(snapshot.pose);
}

void EditController::adoptLatent(const std::vector<float>& latent, const QString& step_name) {
  if (!session_) return;
  endDrag();
  const EditSnapshot before = state_.snapshot();
  state_.setPose(Pose{latent, std::nullopt});
  if (state_.snapshot() == before) return;
  push(step_name, before);
  showLatentInPanel(latent);
  display(state_.pose());
}

void EditController::showTimelinePose(const Pose& pose) {
  if (!session_ || pose.latent.size() != state_.pose().latent.size()) return;
  endDrag();
  state_.setPose(pose);
  showLatentInPanel(pose.latent);
  display(pose);
}

void EditController::loadSnapshot(const EditSnapshot& snapshot) {
  undo_.clear();
  apply(snapshot);
  undo_.setClean();
}

void EditController::display(const Pose& pose) {
  if (!worker_) return;
  worker_->cancel();
  first_valid_request_ = worker_->evaluate(pose);
}

void EditController::showLatentInPanel(const std::vector<float>& latent) {
  const QSignalBlocker block(latent_);  // shown, not edited: no decode, no undo step
  latent_->setLatent(latent);
}

void EditController::refreshMarkers() {
  EditMarkers markers;
  markers.selected.assign(state_.selection().begin(), state_.selection().end());
  for (const auto& entry : state_.pins()) markers.pinned.push_back(entry.first);
  std::map<int, Eigen::Vector3d> targets = state_.handles();
  for (const auto& [node, target] : drag_targets_) targets[node] = target;
  for (const auto& [node, target] : targets) {
    if (node < 0 || node >= shown_.nodes.rows()) continue;
    markers.handles.push_back({node, target, (shown_.nodes.row(node).transpose() - target).norm()});
  }
  if (session_) markers.units = QString::fromStdString(session_->info().units);
  view_->setEditMarkers(markers);
}

void EditController::pinSelected() {
  if (!session_ || state_.selection().empty()) return;
  graphShown();
  const EditSnapshot before = state_.snapshot();
  if (symmetry_) state_.select(withCounterparts(state_.selection()), SelectionMode::Add);
  state_.pinSelected(shown_.nodes);
  if (state_.snapshot() != before) push(tr("Pin %1").arg(nodes_text(state_.selection().size())), before);
}

void EditController::unpinSelected() {
  if (!session_) return;
  const EditSnapshot before = state_.snapshot();
  if (symmetry_) state_.select(withCounterparts(state_.selection()), SelectionMode::Add);
  state_.unpinSelected();
  if (state_.snapshot() != before) push(tr("Unpin %1").arg(nodes_text(state_.selection().size())), before);
}

void EditController::clearHandles() {
  if (!session_) return;
  const EditSnapshot before = state_.snapshot();
  state_.clearHandles();
  if (state_.snapshot() != before) push(tr("Clear handles"), before);
}

void EditController::setSolver(const SolverSettings& settings) {
  if (!session_) return;
  const EditSnapshot before = state_.snapshot();
  state_.setSolver(settings);
  updateSymmetry();
  if (state_.snapshot() == before) return;
  if (settings.mirror != before.solver.mirror)
    push(settings.mirror ? tr("Mirror %1").arg(edit::mirror_choice_name(*settings.mirror)) : tr("Mirror off"), before);
  else
    push(tr("Solver %1").arg(edit::solver_kind_name(settings.kind)), before);
}

std::vector<Pose> EditController::historyPoses() const {
  std::vector<Pose> poses;
  for (int i = 0; i < undo_.index(); ++i) {
    const auto* step = dynamic_cast<const EditStepCommand*>(undo_.command(i));
    if (!step) continue;  // a keyframe step
    if (poses.empty()) poses.push_back(step->before().pose);
    if (step->after().pose != poses.back()) poses.push_back(step->after().pose);
  }
  return poses;
}

void EditController::updateSymmetry() {
  const auto choice = state_.solver().mirror;
  if (!session_ || (symmetry_computed_ && choice == mirror_choice_)) return;
  mirror_choice_ = choice;
  symmetry_computed_ = true;
  symmetry_.reset();
  if (!choice) {
    solver_panel_->setMirrorStatus(QString());
    return;
  }
  try {
    symmetry_ = edit::model_symmetry(session_->model(), *choice);
  } catch (const std::exception& e) {
    emit failed(tr("Symmetry"), QString::fromStdString(e.what()));
  }
  if (!symmetry_) {
    solver_panel_->setMirrorStatus(tr("No mirror plane mirrors this model to within %1% of its size: choose X, Y or Z.")
                                       .arg(100 * kMirrorTolerance));
    return;
  }
  const Eigen::Vector3d& n = symmetry_->plane.normal;
  solver_panel_->setMirrorStatus(tr("Plane (%1, %2, %3) · p = %4; mirror error %5% of the model")
                                     .arg(n.x(), 0, 'f', 3).arg(n.y(), 0, 'f', 3).arg(n.z(), 0, 'f', 3)
                                     .arg(symmetry_->plane.offset, 0, 'g', 4)
                                     .arg(100 * symmetry_->error, 0, 'f', 2));
}

std::vector<int> EditController::withCounterparts(const std::set<int>& nodes) const {
  std::set<int> out = nodes;
  if (symmetry_)
    for (int l : nodes)
      if (l >= 0 && l < static_cast<int>(symmetry_->counterpart.size())) out.insert(symmetry_->counterpart[static_cast<size_t>(l)]);
  return {out.begin(), out.end()};
}

void EditController::cancelSolve() {
  if (!worker_) return;
  worker_->cancel();
  if (!drag_finishing_) {
    // What was cancelled may have been the evaluation of an undo, a redo, a re-encode or a timeline
    // pose: the view must still come to show the edit's pose (found by --monkey, issue 31: after
    // Cancel the view kept the previous pose while the sliders and the edit had the new one).
    if (!dragging_ && shown_.pose != state_.pose()) display(state_.pose());
    return;
  }
  endDrag();
  if (shown_.pose != state_.pose()) display(state_.pose());
  solver_panel_->setSolving(false);
}

void EditController::endDrag() {
  if (!dragging_ && !drag_finishing_) return;
  dragging_ = false;
  drag_finishing_ = true;
  // A dropped request never reports: let the running one stop, take what it reported, and end
  // the drag on the last result of this drag (or where it began when there is none).
  worker_->cancel();
  worker_->waitForIdle(5000);
  worker_->deliverPending();
  if (!drag_finishing_) return;  // its final result came with the pending ones and was committed
  if (last_solve_.gesture == gesture_) {
    commitDrag();
  } else {
    drag_finishing_ = false;
    drag_targets_.clear();
    state_.restore(drag_before_);
    showLatentInPanel(state_.pose().latent);
  }
}

void EditController::reencode() {
  if (!session_ || shown_.vertices.rows() == 0) return;
  auto session = session_;
  const Vertices mesh = shown_.vertices;
  solver_panel_->setReport(tr("Re-encoding…"));
  run_in_background<std::vector<float>>(
      this, [session, mesh] { return edit::Editor(session->model()).reencode(mesh); },
      // A model opened meanwhile drops the result: it is a latent of the one before (seen as
      // "latent has 8 values, the model expects 32" under TSan's slower threads).
      [this, session](std::vector<float> latent) {
        if (session != session_) return;
        const EditSnapshot before = state_.snapshot();
        state_.setPose(Pose{std::move(latent), std::nullopt});
        push(tr("Re-encode"), before);
        showLatentInPanel(state_.pose().latent);
        display(state_.pose());
        solver_panel_->setReport(tr("Re-encoded: the sliders show the nearest latent."));
      },
      [this, session](const QString& message) {
        if (session == session_) emit failed(tr("Re-encode failed"), message);
      });
}

}  // namespace demea::studio
