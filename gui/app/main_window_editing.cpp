// MainWindow: the editing dock, the Edit menu, sessions and crash recovery (split from
// main_window.cpp; the editing itself is editing/edit_controller and editing/session_manager).
#include <QAction>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QStatusBar>
#include <QUndoStack>

#include "panels/heatmap_panel.hpp"
#include "panels/latent_panel.hpp"
#include "main_window.hpp"
#include "views/mesh_view.hpp"
#if DEMEA_STUDIO_WITH_MODEL
#include "editing/edit_controller.hpp"
#include "editing/session_manager.hpp"
#include "model_session.hpp"
#include "workers/async_task.hpp"
#include "demea/io/sequence_io.hpp"
#include "panels/solver_panel.hpp"
#include "editing/edit_commands.hpp"
#include "panels/timeline_panel.hpp"
#include "demea/io/export.hpp"
#include "dialogs/export_dialog.hpp"
#include "export_choices.hpp"
#include "workers/export_job.hpp"
#endif

namespace demea::studio {

void MainWindow::buildEditing() {
#if DEMEA_STUDIO_WITH_MODEL
  solver_panel_ = new SolverPanel(this);
  auto* dock = new QDockWidget(tr("Editing"), this);
  dock->setObjectName("editingDock");
  dock->setWidget(solver_panel_);
  addDockWidget(Qt::RightDockWidgetArea, dock);
  edit_ = new EditController(view_, latent_, solver_panel_, this);
  // The controller hears of a slider edit before the decode starts, so that the decoded mesh
  // finds the edited latent already current (see EditController::showDecoded).
  disconnect(latent_, &LatentPanel::latentChanged, this, &MainWindow::requestDecode);
  connect(latent_, &LatentPanel::latentChanged, this, &MainWindow::requestDecode);
  connect(edit_, &EditController::meshShown, heatmap_, &HeatmapPanel::refresh);
  connect(edit_, &EditController::failed, this, &MainWindow::showError);
  connect(graph_action_, &QAction::toggled, edit_, [this](bool on) {
    if (on) edit_->graphShown();
  });
  connect(edit_->undoStack(), &QUndoStack::cleanChanged, this, [this](bool clean) { setWindowModified(!clean); });
  sessions_ = new SessionManager(
      edit_, view_, [this](const QString& path) { return openBundle(path); },
      [this] { return session_ ? QString::fromStdString(session_->path()) : QString(); }, this);
  connect(sessions_, &SessionManager::failed, this, &MainWindow::showError);
  connect(sessions_, &SessionManager::autosaved, this,
          [this](const QString& path) { statusBar()->showMessage(tr("Autosaved %1").arg(path), 3000); });

  timeline_ = new TimelinePanel(this);
  auto* timeline_dock = new QDockWidget(tr("Keyframes"), this);
  timeline_dock->setObjectName("keyframesDock");
  timeline_dock->setWidget(timeline_);
  addDockWidget(Qt::BottomDockWidgetArea, timeline_dock);
  if (QDockWidget* interpolation = findChild<QDockWidget*>("interpolationDock")) tabifyDockWidget(interpolation, timeline_dock);
  connect(sessions_, &SessionManager::keyframesChanged, this, [this] { timeline_->setKeyframes(sessions_->keyframes()); });
  // Adding and removing keys are undo steps on the editing stack, beside the pose edits.
  auto change_keys = [this](const QString& step, std::vector<Keyframe> keys) {
    std::vector<Keyframe> before = sessions_->keyframes();
    sessions_->setKeyframes(keys);
    edit_->undoStack()->push(new KeyframesStepCommand(step, std::move(before), std::move(keys),
                                                      [this](const std::vector<Keyframe>& k) { sessions_->setKeyframes(k); }));
  };
  connect(timeline_, &TimelinePanel::addKeyRequested, this, [this, change_keys](double time) {
    if (!edit_->active()) return;
    std::vector<Keyframe> keys = sessions_->keyframes();
    insert_keyframe(keys, Keyframe{time, edit_->state().pose()});
    change_keys(tr("Add keyframe at %1 s").arg(time, 0, 'f', 2), std::move(keys));
  });
  connect(timeline_, &TimelinePanel::removeKeyRequested, this, [this, change_keys](int index) {
    std::vector<Keyframe> keys = sessions_->keyframes();
    if (!edit_->active() || index < 0 || static_cast<size_t>(index) >= keys.size()) return;
    const double time = keys[static_cast<size_t>(index)].time;
    keys.erase(keys.begin() + index);
    change_keys(tr("Remove keyframe at %1 s").arg(time, 0, 'f', 2), std::move(keys));
  });
  connect(timeline_, &TimelinePanel::timeChanged, this, [this](double time) {
    edit_->showTimelinePose(pose_at(sessions_->keyframes(), time, timeline_->interpolation()));
  });
  connect(timeline_, &TimelinePanel::exportRequested, this, &MainWindow::exportKeyframes);

  QMenu* edit = new QMenu(tr("&Edit"), this);
  QAction* view_menu = menuBar()->actions().value(1);  // File, View, …: Edit goes between
  menuBar()->insertMenu(view_menu, edit);
  QAction* undo = edit_->undoStack()->createUndoAction(this, tr("&Undo"));
  undo->setObjectName("undo");
  undo->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Z));
  QAction* redo = edit_->undoStack()->createRedoAction(this, tr("&Redo"));
  redo->setObjectName("redo");
  redo->setShortcuts({QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), QKeySequence(Qt::CTRL | Qt::Key_Y)});
  edit->addActions({undo, redo});
  edit->addSeparator();
  edit->addAction(tr("&Pin selected nodes"), QKeySequence(Qt::Key_P), edit_, &EditController::pinSelected);
  edit->addAction(tr("U&npin selected nodes"), QKeySequence(Qt::Key_U), edit_, &EditController::unpinSelected);
  edit->addAction(tr("&Clear handles"), edit_, &EditController::clearHandles);
  edit->addAction(tr("&Re-encode edited mesh"), edit_, &EditController::reencode);
  edit->addAction(tr("Cancel &solve"), QKeySequence(Qt::Key_Escape), edit_, &EditController::cancelSolve);
  edit->addSeparator();
  edit->addAction(tr("&Open session…"), this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Open editing session"), QString(),
                                                      tr("DEMEA Studio sessions (*.demea-session);;All files (*)"));
    if (!path.isEmpty()) openSession(path);
  });
  edit->addAction(tr("&Save session"), QKeySequence::Save, this, [this] {
    if (!sessions_->sessionPath().isEmpty()) saveSession(sessions_->sessionPath());
    else saveSessionDialog();
  });
  edit->addAction(tr("Save session &as…"), this, &MainWindow::saveSessionDialog);
  edit->addAction(tr("Export edit &history…"), this, [this] {
    ExportDialog dialog(ExportKind::Animation, "edit-history", this);
    if (dialog.exec() == QDialog::Accepted && !dialog.path().isEmpty()) exportEditHistoryAs(dialog.path(), dialog.choices());
  });
  edit->addSeparator();
  edit->addAction(dock->toggleViewAction());
#endif
}

ExportJob* MainWindow::exportEditHistoryAs(const QString& target, const ExportChoices& choices, bool show_dialog) {
#if DEMEA_STUDIO_WITH_MODEL
  const std::vector<Pose> poses = edit_ ? edit_->historyPoses() : std::vector<Pose>{};
  if (!session_ || poses.size() < 2) {
    showError(tr("No edit history to export"), tr("%1: make at least one edit that moves the pose first").arg(target));
    return nullptr;
  }
  const auto session = session_;
  const ExportOptions options = to_export_options(choices, session->info().units, session->meshTemplate().representative,
                                                  "edit-history", session->info().up);
  const std::string path = target.toStdString();
  auto* job = new ExportJob(this, tr("Exporting %1 steps…").arg(poses.size()),
                            [session, poses, path, options](TaskProgress& progress) {
                              std::vector<Vertices> frames;
                              const Progress evaluating = progress.progressFor(0);
                              for (const Pose& pose : poses) {
                                frames.push_back(evaluate_pose(session->model(), pose).vertices);
                                if (!evaluating.update(static_cast<long long>(frames.size()),
                                                       static_cast<long long>(poses.size()), "evaluating the steps"))
                                  throw Cancelled();
                              }
                              const Progress writing = progress.progressFor(1);
                              return export_animation(path, frames, session->meshTemplate().mesh.F,
                                                      session->info().units, options, &writing);
                            }, show_dialog);
  connectExportJob(job, tr("Cannot export the edit history"));
  return job;
#else
  (void)target, (void)choices, (void)show_dialog;
  showError(tr("No edit history to export"), tr("this build of Studio cannot open models"));
  return nullptr;
#endif
}

void MainWindow::exportKeyframes(const QString& target) {
#if DEMEA_STUDIO_WITH_MODEL
  if (!session_ || sessions_->keyframes().size() < 2) {
    showError(tr("Cannot export keyframes"), tr("%1: add at least two keyframes first").arg(target));
    return;
  }
  auto session = session_;
  const std::vector<Pose> poses = sample_keyframes(sessions_->keyframes(), TimelinePanel::kFramesPerSecond, timeline_->interpolation());
  statusBar()->showMessage(tr("Exporting %1 frames…").arg(poses.size()));
  run_in_background<std::vector<std::string>>(
      this,
      [session, poses, target] {
        std::vector<Vertices> frames;
        for (const Pose& pose : poses) frames.push_back(evaluate_pose(session->model(), pose).vertices);
        return save_sequence(target.toStdString(), "keyframes", frames, session->meshTemplate().mesh.F,
                             session->info().units, TimelinePanel::kFramesPerSecond);
      },
      [this](std::vector<std::string> paths) {
        statusBar()->showMessage(tr("Wrote %1 file(s), first %2").arg(paths.size()).arg(QString::fromStdString(paths.empty() ? std::string() : paths.front())));
        last_export_ = paths;
      },
      [this](const QString& message) { showError(tr("Cannot export keyframes"), message); });
#else
  showError(tr("Cannot export keyframes"), tr("%1: this build has no model library").arg(target));
#endif
}

bool MainWindow::saveSession(const QString& path) {
#if DEMEA_STUDIO_WITH_MODEL
  try {
    sessions_->save(path);
  } catch (const std::exception& e) {
    showError(tr("Cannot save session"), QString::fromStdString(e.what()));
    return false;
  }
  statusBar()->showMessage(tr("Saved session %1").arg(path));
  return true;
#else
  showError(tr("Cannot save session"), tr("%1: this build has no model library").arg(path));
  return false;
#endif
}

void MainWindow::saveSessionDialog() {
  QString path = QFileDialog::getSaveFileName(this, tr("Save editing session"), "pose.demea-session",
                                              tr("DEMEA Studio sessions (*.demea-session)"));
  if (path.isEmpty()) return;
  if (!path.endsWith(".demea-session")) path += ".demea-session";
  saveSession(path);
}

bool MainWindow::openSession(const QString& path) {
#if DEMEA_STUDIO_WITH_MODEL
  try {
    sessions_->open(path);
  } catch (const std::exception& e) {
    showError(tr("Cannot open session"), QString::fromStdString(e.what()));
    return false;
  }
  statusBar()->showMessage(tr("Opened session %1").arg(path));
  return true;
#else
  showError(tr("Cannot open session"), tr("%1: this build has no model library").arg(path));
  return false;
#endif
}

bool MainWindow::offerRecovery() {
#if DEMEA_STUDIO_WITH_MODEL
  const QStringList pending = SessionManager::pendingRecoveries();
  if (pending.isEmpty()) return false;
  const QString path = pending.first();
  QMessageBox box(QMessageBox::Question, tr("Restore unsaved edits?"),
                  tr("DEMEA Studio did not close properly. An autosave of your editing session was found:\n%1")
                      .arg(path),
                  QMessageBox::NoButton, this);
  QPushButton* restore = box.addButton(tr("Restore"), QMessageBox::AcceptRole);
  box.addButton(tr("Discard"), QMessageBox::DestructiveRole);
  box.setObjectName("recoveryOffer");
  box.exec();
  if (box.clickedButton() != static_cast<QAbstractButton*>(restore)) {
    SessionManager::discard(path);
    return false;
  }
  try {
    sessions_->restore(path);
  } catch (const std::exception& e) {
    showError(tr("Cannot restore session"), QString::fromStdString(e.what()));
    return false;
  }
  statusBar()->showMessage(tr("Restored the autosaved session"));
  return true;
#else
  return false;
#endif
}

}  // namespace demea::studio
