// Editing the demo hand in Studio (issue 11): select, box-select, pin, drag, undo, redo, slider
// gestures, sessions saved and reopened, a bad session file, the screenshot of a posed hand, and
// crash recovery after SIGKILL. Runs on the shipped bundle resources/models/hand-demea-8.demea.
#include <QAction>
#include <QApplication>
#include <QDir>
#include <QDockWidget>
#include <QFile>
#include <QLabel>
#include <QMenu>
#include <QMessageBox>
#include <QProcess>
#include <QPushButton>
#include <QSignalSpy>
#include <QSlider>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QTimer>
#include <QUndoStack>
#include <QtTest>
#include <algorithm>
#include <iostream>
#include <numeric>
#include <nlohmann/json.hpp>

#include "workers/decode_worker.hpp"
#include "demea/edit/editor.hpp"
#include "demea/edit/node_transforms.hpp"
#include "point_cache.hpp"
#include "editing/edit_controller.hpp"
#include "workers/async_task.hpp"
#include "export_choices.hpp"
#include "workers/export_job.hpp"
#include "editing/session_file.hpp"
#include "editing/keyframes.hpp"
#include "editing/session_manager.hpp"
#include "panels/latent_panel.hpp"
#include "main_window.hpp"
#include "views/edit_overlay.hpp"
#include "views/mesh_view.hpp"
#include "model_session.hpp"
#include "panels/timeline_panel.hpp"
#include "workers/solve_worker.hpp"
#include "studio_cli.hpp"
#include "studio_test_main.hpp"
#include "vtk_gl_widget.hpp"

using namespace demea;
using namespace demea::studio;

namespace {

void send_mouse(QWidget* widget, QEvent::Type type, const QPoint& at, Qt::MouseButtons buttons,
                Qt::KeyboardModifiers modifiers) {
  QMouseEvent event(type, QPointF(at), widget->mapToGlobal(QPointF(at)),
                    type == QEvent::MouseMove ? Qt::NoButton : Qt::LeftButton, buttons, modifiers);
  QApplication::sendEvent(widget, &event);
}

// A left-button drag from `from` to `to` in `steps` moves, as a hand would make it.
void drag(QWidget* widget, const QPoint& from, const QPoint& to, Qt::KeyboardModifiers modifiers, int steps = 6) {
  send_mouse(widget, QEvent::MouseButtonPress, from, Qt::LeftButton, modifiers);
  for (int k = 1; k <= steps; ++k) {
    send_mouse(widget, QEvent::MouseMove, from + (to - from) * k / steps, Qt::LeftButton, modifiers);
    QTest::qWait(15);
  }
  send_mouse(widget, QEvent::MouseButtonRelease, to, Qt::NoButton, modifiers);
}

void click(QWidget* widget, const QPoint& at, Qt::KeyboardModifiers modifiers = Qt::NoModifier) {
  send_mouse(widget, QEvent::MouseButtonPress, at, Qt::LeftButton, modifiers);
  send_mouse(widget, QEvent::MouseButtonRelease, at, Qt::NoButton, modifiers);
}

// Sanitizer builds solve several times slower (ASan: 7 of 14 functions passed 20 s on a loaded
// machine while the solver was still iterating); the limit only guards against a hang.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr int kSettleMs = 120000;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr int kSettleMs = 120000;
#else
constexpr int kSettleMs = 20000;
#endif
#else
constexpr int kSettleMs = 20000;
#endif

bool settle(EditController* edit, int ms = kSettleMs) {
  QElapsedTimer timer;
  timer.start();
  while (edit->busy() && timer.elapsed() < ms) QTest::qWait(10);
  QTest::qWait(30);
  return !edit->busy();
}

// Whether no other node appears within the view's 14-pixel pick reach of `node`, so a click on
// it picks it and nothing else.
bool clickable(const MeshView& view, int node) {
  const QPoint at = view.nodeScreenPosition(node);
  if (!view.rect().adjusted(20, 20, -20, -20).contains(at)) return false;
  for (int l = 0; l < view.graphNodes().rows(); ++l)
    if (l != node && (view.nodeScreenPosition(l) - at).manhattanLength() < 24) return false;
  return true;
}

// The node the test drags: the highest clickable node in the front view (a fingertip).
int top_node(const MeshView& view) {
  const Vertices& nodes = view.graphNodes();
  int best = -1;
  for (int l = 0; l < nodes.rows(); ++l)
    if (clickable(view, l) && (best < 0 || nodes(l, 1) > nodes(best, 1))) best = l;
  return best;
}

// The clickable node farthest from `from` (to pin: the wrist, away from a dragged fingertip).
int farthest_node(const MeshView& view, int from) {
  const Vertices& nodes = view.graphNodes();
  int best = -1;
  double distance = -1;
  for (int l = 0; l < nodes.rows(); ++l) {
    const double d = (nodes.row(l) - nodes.row(from)).norm();
    if (clickable(view, l) && d > distance) best = l, distance = d;
  }
  return best;
}

std::unique_ptr<MainWindow> open_demo_window() {
  auto window = std::make_unique<MainWindow>();
  window->setHeadless(true);
  window->resize(1100, 800);
  window->show();
  if (!QTest::qWaitForWindowExposed(window.get())) return nullptr;
  if (!window->openBundle(MainWindow::shippedModelPath("hand-demea-8.demea"))) return nullptr;
  return window;
}

// --crash-child: opens the demo, pins a node, moves a latent, waits for the autosave, prints the
// expected state and then waits to be killed.
int run_crash_child() {
  QStandardPaths::setTestModeEnabled(true);
  auto window = open_demo_window();
  if (!window) return 2;
  EditController* edit = window->editController();
  window->sessionManager()->setAutosaveInterval(150);
  edit->state().select({3}, SelectionMode::Replace);
  edit->pinSelected();
  window->latentPanel()->setValue(1, 1.25f);
  QSignalSpy autosaved(window->sessionManager(), &SessionManager::autosaved);
  if (!autosaved.wait(10000)) return 3;
  const EditSnapshot& s = edit->state().snapshot();
  nlohmann::json expected = {{"latent", s.pose.latent}, {"pins", nlohmann::json::array()}};
  for (const auto& [node, position] : s.pins) expected["pins"].push_back({node, position.x(), position.y(), position.z()});
  std::cout << "AUTOSAVED " << expected.dump() << std::endl;
  for (;;) QTest::qWait(1000);  // mid-edit until SIGKILL
}

}  // namespace

class EditingTest : public QObject {
  Q_OBJECT
 private:
  QTemporaryDir dir_;
  std::unique_ptr<MainWindow> window_;
  EditController* edit_ = nullptr;
  MeshView* view_ = nullptr;

 private slots:
  void initTestCase() {
    QStandardPaths::setTestModeEnabled(true);
    QVERIFY(dir_.isValid());
    if (MainWindow::shippedModelPath("hand-demea-8.demea").isEmpty()) QSKIP("no shipped demo bundle");
    window_ = open_demo_window();
    QVERIFY(window_);
    edit_ = window_->editController();
    QVERIFY(edit_ && edit_->active());
    view_ = window_->view();
    view_->setHandleMode(true);
    QVERIFY(view_->graphVisible());
    QVERIFY(settle(edit_));
    QTest::qWait(100);
  }

  // A re-encode still running when another model opens is dropped: its latent belongs to the model
  // before (--monkey 2000 seed 3 under TSan: "latent has 8 values, the model expects 32").
  void aReencodeFinishingAfterAnotherModelOpenedIsDropped() {
    const QString other = MainWindow::shippedModelPath("hand-demea-32.demea");
    if (other.isEmpty()) QSKIP("no shipped hand-demea-32 bundle");
    auto window = open_demo_window();
    QVERIFY(window);
    EditController* edit = window->editController();
    QVERIFY(settle(edit));
    QSignalSpy failures(edit, &EditController::failed);
    edit->reencode();  // its result can arrive only through the event loop, after the next line
    QVERIFY(window->openBundle(other));
    QTRY_COMPARE_WITH_TIMEOUT(background_tasks_running().load(), 0, 30000);
    QVERIFY(settle(edit));
    QCOMPARE(failures.count(), 0);
    QCOMPARE(edit->state().pose().latent.size(), size_t{32});
    QCOMPARE(edit->undoStack()->count(), 0);
  }

  // A new user who wants to pose a character is offered the body first; the hand stays shipped as
  // the smallest demo.
  void demoModelsOfferTheBodyCharacterFirst() {
    const QStringList offered = MainWindow::demoModelPaths();
    QVERIFY2(!offered.isEmpty() && offered.first().endsWith("/body-demea-32.demea"), qPrintable(offered.join(", ")));
    QCOMPARE(MainWindow::demoModelPath(), offered.first());
    QVERIFY(offered.contains(MainWindow::shippedModelPath("hand-demea-8.demea")));
    QVERIFY(MainWindow::shippedModelPath("no-such-model.demea").isEmpty());
    auto* menu = window_->findChild<QMenu*>("demoModelsMenu");
    QVERIFY(menu);
    QCOMPARE(menu->actions().size(), offered.size());
    QVERIFY2(menu->actions().first()->text().contains("character to pose"), qPrintable(menu->actions().first()->text()));
  }

  void clickShiftClickAndBoxSelectNodes() {
    const Vertices& nodes = view_->graphNodes();
    QVERIFY(nodes.rows() > 10);
    const int a = top_node(*view_), b = farthest_node(*view_, a);
    QVERIFY(a >= 0 && b >= 0);
    click(view_, view_->nodeScreenPosition(a));
    QVERIFY2(edit_->state().selection() == std::set<int>{a},
             qPrintable(QString("node %1 at (%2, %3) of %4 x %5, %6 selected").arg(a)
                            .arg(view_->nodeScreenPosition(a).x()).arg(view_->nodeScreenPosition(a).y())
                            .arg(view_->width()).arg(view_->height()).arg(edit_->state().selection().size())));
    click(view_, view_->nodeScreenPosition(b), Qt::ShiftModifier);
    QCOMPARE(edit_->state().selection(), (std::set<int>{a, b}));
    click(view_, view_->nodeScreenPosition(b), Qt::ShiftModifier);  // Shift-click again removes
    QCOMPARE(edit_->state().selection(), (std::set<int>{a}));
    // Ctrl+drag a box over the middle of the view.
    const QRect box(view_->width() / 3, view_->height() / 3, view_->width() / 3, view_->height() / 3);
    const std::vector<int> inside = view_->nodesInRect(box);
    QVERIFY(!inside.empty());
    drag(view_, box.topLeft(), box.bottomRight(), Qt::ControlModifier);
    // (A quick frame between the two projections may round a node on the box's edge the other
    // way, so the box is compared with its contents at release too.)
    const std::vector<int> inside_now = view_->nodesInRect(box);
    QVERIFY2(edit_->state().selection() == std::set<int>(inside.begin(), inside.end()) ||
                 edit_->state().selection() == std::set<int>(inside_now.begin(), inside_now.end()),
             qPrintable(QString("%1 selected, %2 inside").arg(edit_->state().selection().size()).arg(inside.size())));
    click(view_, QPoint(5, 5));  // empty space: nothing selected
    QVERIFY(edit_->state().selection().empty());
    QCOMPARE(edit_->undoStack()->count(), 0);  // selecting is not an edit
    QVERIFY(!window_->isWindowModified());
  }

  void pinDragUndoRedo() {
    auto session = ModelSession::open(MainWindow::shippedModelPath("hand-demea-8.demea").toStdString());
    const double diagonal = edit::bounding_box_diagonal(session->meshTemplate().mesh.V);
    const Vertices start_nodes = edit_->shownNodes();
    const std::vector<float> start_latent = edit_->state().pose().latent;
    const int tip = top_node(*view_), pinned = farthest_node(*view_, tip);
    QVERIFY(tip >= 0 && pinned >= 0);

    click(view_, view_->nodeScreenPosition(pinned));
    edit_->pinSelected();
    QCOMPARE(edit_->state().pins().size(), size_t(1));
    QVERIFY(edit_->state().pins().count(pinned));
    QVERIFY((edit_->state().pins().at(pinned) - start_nodes.row(pinned).transpose()).norm() < 1e-9);
    QCOMPARE(edit_->undoStack()->count(), 1);
    QVERIFY(window_->isWindowModified());
    QVERIFY(window_->windowTitle().contains("[*]"));

    // Drag the fingertip 40 pixels up.
    const QPoint from = view_->nodeScreenPosition(tip);
    click(view_, from);
    drag(view_, from, from - QPoint(0, 40), Qt::NoModifier);
    QVERIFY(settle(edit_));
    QCOMPARE(edit_->undoStack()->count(), 2);
    QCOMPARE(edit_->state().handles().size(), size_t(1));
    QVERIFY(edit_->state().handles().count(tip));
    const Eigen::Vector3d target = edit_->state().handles().at(tip);
    const double asked = (target - start_nodes.row(tip).transpose()).norm();
    QVERIFY2(asked > 0.02 * diagonal, qPrintable(QString::number(asked / diagonal)));
    const Vertices after = edit_->shownNodes();
    const double reached = (after.row(tip).transpose() - target).norm();
    // The learned solve follows only as far as the prior finds plausible (on the demo hand's
    // fingertips hardly at all: the hybrid test below meets the target), never away from it.
    QVERIFY2(reached < asked, qPrintable(QString("residual %1 of %2; %3").arg(reached).arg(asked).arg(
                                                    window_->findChild<QLabel*>("solveReport")->text())));
    const double pin_moved = (after.row(pinned) - start_nodes.row(pinned)).norm();
    QVERIFY2(pin_moved < 0.01 * diagonal, qPrintable(QString::number(pin_moved / diagonal)));
    // The graph on screen is the graph of the pose on screen, and of the mesh.
    QVERIFY((after - session->deformedNodes(edit_->shownPose().latent)).cwiseAbs().maxCoeff() < 1e-5);
    QVERIFY((view_->positions() - session->decode(edit_->shownPose().latent)).cwiseAbs().maxCoeff() < 1e-5);
    QCOMPARE(edit_->state().pose().latent, edit_->shownPose().latent);
    QCOMPARE(window_->latentPanel()->latent(), edit_->state().pose().latent);
    QCOMPARE(view_->editMarkers().handles.size(), size_t(1));
    QVERIFY(std::abs(view_->editMarkers().handles[0].residual - reached) < 1e-9);
    const std::vector<float> dragged_latent = edit_->state().pose().latent;
    QVERIFY(dragged_latent != start_latent);

    // Undo the drag: the pose, the handles, the mesh and the graph come back.
    edit_->undoStack()->undo();
    QVERIFY(settle(edit_));
    QTRY_VERIFY_WITH_TIMEOUT(edit_->shownPose().latent == start_latent, 5000);
    QVERIFY(edit_->state().handles().empty());
    QCOMPARE(edit_->state().pins().size(), size_t(1));
    QVERIFY((view_->graphNodes() - start_nodes).cwiseAbs().maxCoeff() < 1e-5);
    QCOMPARE(window_->latentPanel()->latent(), start_latent);
    edit_->undoStack()->undo();
    QVERIFY(edit_->state().pins().empty());
    QVERIFY(!window_->isWindowModified());
    // Redo both.
    edit_->undoStack()->redo();
    edit_->undoStack()->redo();
    QVERIFY(settle(edit_));
    QTRY_VERIFY_WITH_TIMEOUT(edit_->shownPose().latent == dragged_latent, 5000);
    QCOMPARE(edit_->state().handles().size(), size_t(1));
    QCOMPARE(edit_->state().pins().size(), size_t(1));
    QVERIFY((view_->graphNodes() - after).cwiseAbs().maxCoeff() < 1e-5);
  }

  void oneSliderDragIsOneUndoStep() {
    const int before = edit_->undoStack()->count();
    const std::vector<float> latent = edit_->state().pose().latent;
    QSlider* slider = window_->latentPanel()->slider(0);
    emit slider->sliderPressed();
    for (int k = 1; k <= 5; ++k) slider->setValue(slider->value() + 20);
    emit slider->sliderReleased();
    QCOMPARE(edit_->undoStack()->count(), before + 1);
    QVERIFY(edit_->state().pose().latent != latent);
    edit_->undoStack()->undo();
    QCOMPARE(edit_->state().pose().latent, latent);
    edit_->undoStack()->redo();
    QVERIFY(settle(edit_));
    // The drawn graph is the decoded latent's, also after slider frames drawn with the graph hidden.
    auto session = ModelSession::open(MainWindow::shippedModelPath("hand-demea-8.demea").toStdString());
    QAction* graph = nullptr;
    for (QAction* action : window_->findChildren<QAction*>())
      if (action->text() == QObject::tr("ED &graph")) graph = action;
    QVERIFY(graph);
    graph->setChecked(false);
    window_->latentPanel()->setValue(2, window_->latentPanel()->latent()[2] + 0.5f);
    QTRY_VERIFY_WITH_TIMEOUT(!window_->decodeWorker()->busy(), 5000);
    QTest::qWait(50);
    graph->setChecked(true);
    QVERIFY(view_->graphVisible());
    QVERIFY((view_->graphNodes() - session->deformedNodes(edit_->state().pose().latent)).cwiseAbs().maxCoeff() < 1e-5);
    QVERIFY((view_->positions() - session->decode(edit_->state().pose().latent)).cwiseAbs().maxCoeff() < 1e-5);
    view_->setHandleMode(true);
  }

  void solverChangeIsAStepAndHybridMeetsTheHandle() {
    const int before = edit_->undoStack()->count();
    SolverSettings hybrid = edit_->state().solver();
    hybrid.kind = edit::SolverKind::Hybrid;
    edit_->setSolver(hybrid);
    QCOMPARE(edit_->undoStack()->count(), before + 1);
    const int tip = edit_->state().handles().begin()->first;
    const QPoint from = view_->nodeScreenPosition(tip);
    click(view_, from);
    drag(view_, from, from + QPoint(-25, -10), Qt::NoModifier);
    QVERIFY(settle(edit_));
    QVERIFY(edit_->state().pose().ed.has_value());
    const Eigen::Vector3d target = edit_->state().handles().at(tip);
    const double reached = (edit_->shownNodes().row(tip).transpose() - target).norm();
    const double diagonal = edit::bounding_box_diagonal(view_->positions());
    QVERIFY2(reached < 0.01 * diagonal, qPrintable(QString::number(reached / diagonal)));
  }

  void savedSessionReopensTheSameEdit() {
    const QString path = dir_.filePath("pose.demea-session");
    QVERIFY(window_->saveSession(path));
    QVERIFY(!window_->isWindowModified());
    const EditSnapshot saved = edit_->state().snapshot();
    QFile file(path);
    QVERIFY(file.open(QIODevice::ReadOnly));
    const auto j = nlohmann::json::parse(file.readAll().toStdString());
    QCOMPARE(QString::fromStdString(j.at("format").get<std::string>()), QString(kSessionFormat));
    QVERIFY(j.at("bundle").at("sha256").get<std::string>().size() == 64);
    QCOMPARE(j.at("solver").at("kind").get<std::string>(), std::string("hybrid"));
    // Change everything, then reopen.
    edit_->clearHandles();
    window_->latentPanel()->randomSample();
    QVERIFY(edit_->state().snapshot() != saved);
    QVERIFY(window_->openSession(path));
    QVERIFY(settle(edit_));
    QCOMPARE(edit_->state().pose().latent, saved.pose.latent);
    QVERIFY(edit_->state().pose() == saved.pose);
    QCOMPARE(edit_->state().pins().size(), saved.pins.size());
    QCOMPARE(edit_->state().handles().size(), saved.handles.size());
    QVERIFY(edit_->state().solver() == saved.solver);
    QTRY_VERIFY_WITH_TIMEOUT(edit_->shownPose() == saved.pose, 5000);
  }

  void badSessionFilesGiveAnErrorNamingTheFile() {
    const QString garbage = dir_.filePath("garbage.demea-session");
    QFile file(garbage);
    QVERIFY(file.open(QIODevice::WriteOnly));
    file.write("{ not json");
    file.close();
    const EditSnapshot before = edit_->state().snapshot();
    QVERIFY(!window_->openSession(garbage));
    QVERIFY(window_->lastError().contains(garbage));
    QVERIFY(!window_->openSession(dir_.filePath("missing.demea-session")));
    QVERIFY(window_->lastError().contains("missing.demea-session"));
    QVERIFY(edit_->state().snapshot() == before);
  }

  void screenshotOfAPosedHand() {
    // Handles, pins and residuals on a posed hand, for the README (docs/images/studio_editing.png
    // when DEMEA_WRITE_DOC_IMAGES names the folder).
    SolverSettings learned;
    edit_->setSolver(learned);
    edit_->clearHandles();
    std::vector<int> pinned;
    for (const auto& entry : edit_->state().pins()) pinned.push_back(entry.first);
    edit_->state().select(pinned, SelectionMode::Replace);
    edit_->unpinSelected();
    QVERIFY(edit_->state().pins().empty());
    const QList<QDockWidget*> docks = window_->findChildren<QDockWidget*>();
    for (QDockWidget* dock : docks) dock->hide();
    window_->resize(1000, 900);
    QTest::qWait(200);
    view_->setCameraPreset(CameraPreset::Front);
    QTest::qWait(100);
    // Two fingertips (the lowest clickable nodes) dragged together, two wrist nodes pinned.
    std::vector<int> order(static_cast<size_t>(view_->graphNodes().rows()));
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return view_->graphNodes()(a, 1) < view_->graphNodes()(b, 1); });
    std::vector<int> tips, wrist;
    for (int l : order)
      if (clickable(*view_, l) && tips.size() < 2 &&
          (tips.empty() || (view_->nodeScreenPosition(l) - view_->nodeScreenPosition(tips[0])).manhattanLength() > 60))
        tips.push_back(l);
    for (auto it = order.rbegin(); it != order.rend(); ++it)
      if (clickable(*view_, *it) && wrist.size() < 2) wrist.push_back(*it);
    QCOMPARE(tips.size(), size_t(2));
    QCOMPARE(wrist.size(), size_t(2));
    click(view_, view_->nodeScreenPosition(wrist[0]));
    click(view_, view_->nodeScreenPosition(wrist[1]), Qt::ShiftModifier);
    edit_->pinSelected();
    click(view_, view_->nodeScreenPosition(tips[0]));
    click(view_, view_->nodeScreenPosition(tips[1]), Qt::ShiftModifier);
    const QPoint from = view_->nodeScreenPosition(tips[0]);
    drag(view_, from, from + QPoint(80, 40), Qt::NoModifier);
    QVERIFY(settle(edit_));
    QCOMPARE(edit_->state().handles().size(), size_t(2));
    QCOMPARE(view_->editMarkers().handles.size(), size_t(2));
    QCOMPARE(view_->editMarkers().pinned.size(), size_t(2));
    view_->setCameraPreset(CameraPreset::Front);
    QTest::qWait(300);  // the full-resolution frame after the quick ones
    const QString path = dir_.filePath("studio_editing.png");
    QVERIFY(view_->saveScreenshot(path));
    QVERIFY(QFileInfo(path).size() > 10000);
    const QString docs = qEnvironmentVariable("DEMEA_WRITE_DOC_IMAGES");
    if (!docs.isEmpty()) {
      QFile::remove(docs + "/studio_editing.png");
      QVERIFY(QFile::copy(path, docs + "/studio_editing.png"));
    }
    for (QDockWidget* dock : docks) dock->show();
  }

  void solveWorkerSupersedesCancelsAndTagsResultsWithTheirPose() {
    auto session = ModelSession::open(MainWindow::shippedModelPath("hand-demea-8.demea").toStdString());
    SolveWorker worker(session);
    std::vector<PoseUpdate> updates;
    connect(&worker, &SolveWorker::updated, this, [&](const PoseUpdate& u) { updates.push_back(u); });
    const Vertices nodes = session->deformedNodes(session->meanLatent());
    const double diagonal = edit::bounding_box_diagonal(session->meshTemplate().mesh.V);
    SolveRequest request;
    request.gesture = 1;
    request.start.latent = session->meanLatent();
    request.solver.prior_weight = 0.0;
    // Many handles far away: a solve of several slices.
    for (int l = 0; l < nodes.rows(); l += 7)
      request.handles.push_back(edit::target_handle(l, nodes.row(l).transpose() + Eigen::Vector3d(0.1 * diagonal, 0, 0)));
    const long long first = worker.solve(request);
    const long long second = worker.solve(request);  // supersedes the first
    QVERIFY(second > first);
    QTRY_VERIFY_WITH_TIMEOUT(!worker.busy(), 30000);
    QTest::qWait(50);
    QVERIFY(!updates.empty());
    QCOMPARE(updates.back().request, second);
    QVERIFY(updates.back().final);
    // Intermediate results came while it converged, each closer than the last.
    std::vector<const PoseUpdate*> of_second;
    for (const PoseUpdate& u : updates)
      if (u.request == second) of_second.push_back(&u);
    QVERIFY2(of_second.size() >= 2, qPrintable(QString("%1 results").arg(of_second.size())));
    QVERIFY(!of_second.front()->final);
    auto squared_error = [&](const PoseUpdate& u) {
      double sum = 0;
      for (const edit::Handle& h : request.handles) sum += (u.nodes.row(h.node).transpose() - h.target).squaredNorm();
      return sum;
    };
    QVERIFY(squared_error(*of_second.back()) <= squared_error(*of_second.front()));
    for (const PoseUpdate& u : updates) {
      if (u.request == first) QVERIFY(!u.final || u.interrupted);  // stopped early, if it ran at all
      // Each result carries the latent its mesh and graph belong to.
      QVERIFY((u.vertices - session->decode(u.pose.latent)).cwiseAbs().maxCoeff() < 1e-5);
      QVERIFY((u.nodes - session->deformedNodes(u.pose.latent)).cwiseAbs().maxCoeff() < 1e-5);
    }
    // Cancel stops a solve in flight.
    updates.clear();
    request.gesture = 2;
    worker.solve(request);
    worker.cancel();
    QTRY_VERIFY_WITH_TIMEOUT(!worker.busy(), 5000);
    QTest::qWait(50);
    for (const PoseUpdate& u : updates) QVERIFY(u.interrupted || !u.final || u.iterations <= SolveWorker::kStepsPerUpdate);
  }

  void keyframesInterpolatePlayAndExport() {
    const std::vector<float> a = edit_->state().pose().latent;
    std::vector<float> b = a;
    for (float& v : b) v += 1.0f;
    std::vector<Keyframe> keys;
    insert_keyframe(keys, {1.0, Pose{b, std::nullopt}});
    insert_keyframe(keys, {0.0, Pose{a, std::nullopt}});
    QCOMPARE(keys.size(), size_t(2));
    QCOMPARE(keys.front().time, 0.0);
    const Pose half = pose_at(keys, 0.5, KeyInterpolation::Linear);
    for (size_t d = 0; d < a.size(); ++d) QVERIFY(std::abs(half.latent[d] - (a[d] + 0.5f)) < 1e-5f);
    // Smooth passes through the keys too and, with two keys, eases (slower at the ends).
    QVERIFY(pose_at(keys, 1.0, KeyInterpolation::Smooth).latent == b);
    const Pose early = pose_at(keys, 0.1, KeyInterpolation::Smooth);
    QVERIFY(early.latent[0] - a[0] < 0.1f);
    QCOMPARE(sample_keyframes(keys, 30, KeyInterpolation::Linear).size(), size_t(31));

    // Through the window: the timeline's keys, scrubbing shows the pose, export writes the clip.
    TimelinePanel* timeline = window_->timelinePanel();
    QVERIFY(timeline);
    window_->sessionManager()->setKeyframes(keys);
    emit timeline->timeChanged(0.5);
    QVERIFY(settle(edit_));
    QTRY_VERIFY_WITH_TIMEOUT(edit_->shownPose().latent == half.latent, 5000);
    QCOMPARE(window_->latentPanel()->latent(), half.latent);
    const QString glb = dir_.filePath("clip.glb");
    window_->exportKeyframes(glb);
    QTRY_VERIFY_WITH_TIMEOUT(!window_->lastKeyframeExport().empty(), 30000);
    QVERIFY(QFileInfo(glb).size() > 1000);
    QVERIFY(QDir().mkpath(dir_.filePath("frames")));
    window_->exportKeyframes(dir_.filePath("frames"));
    QTRY_VERIFY_WITH_TIMEOUT(window_->lastKeyframeExport().size() == 31, 30000);
    // The panel's Add key keeps the current pose; Play walks the timeline.
    auto* add = timeline->findChild<QPushButton*>("addKey");
    QVERIFY(add);
    add->click();
    QCOMPARE(window_->sessionManager()->keyframes().size(), size_t(3));
    QVERIFY(window_->sessionManager()->keyframes().back().pose == edit_->state().pose());
    // Adding and removing keys are undo steps.
    edit_->undoStack()->undo();
    QCOMPARE(window_->sessionManager()->keyframes().size(), size_t(2));
    edit_->undoStack()->redo();
    QCOMPARE(window_->sessionManager()->keyframes().size(), size_t(3));
    emit timeline->removeKeyRequested(0);
    QCOMPARE(window_->sessionManager()->keyframes().size(), size_t(2));
    QVERIFY(edit_->undoStack()->undoText().startsWith("Remove keyframe"));
    edit_->undoStack()->undo();
    QCOMPARE(window_->sessionManager()->keyframes().size(), size_t(3));
    QCOMPARE(window_->sessionManager()->keyframes().front().time, 0.0);
    const Pose before_play = edit_->shownPose();
    timeline->play();
    QVERIFY(timeline->playing());
    QTRY_VERIFY_WITH_TIMEOUT(edit_->shownPose() != before_play, 5000);
    timeline->stop();
    QVERIFY(settle(edit_));
    window_->sessionManager()->setKeyframes({});
  }

  void mirrorChoiceMirrorsDragsAndPins() {
    auto* status = window_->findChild<QLabel*>("mirrorStatus");
    QVERIFY(status);
    edit_->clearHandles();
    SolverSettings settings = edit_->state().solver();
    settings.kind = edit::SolverKind::Learned;
    // A left hand has no mirror plane: Detect says so and mirrors nothing.
    settings.mirror = edit::MirrorChoice::Detect;
    edit_->setSolver(settings);
    QVERIFY2(status->text().startsWith("No mirror plane"), qPrintable(status->text()));
    // The X plane through the hand's box centre, as an artist would choose it.
    settings.mirror = edit::MirrorChoice::X;
    const int before = edit_->undoStack()->count();
    edit_->setSolver(settings);
    QCOMPARE(edit_->undoStack()->count(), before + 1);
    QVERIFY2(status->text().contains("mirror error"), qPrintable(status->text()));
    const auto symmetry = edit::model_symmetry(ModelSession::open(MainWindow::shippedModelPath("hand-demea-8.demea").toStdString())->model(),
                                               edit::MirrorChoice::X);
    QVERIFY(symmetry.has_value());
    int node = -1;
    for (int l = 0; l < view_->graphNodes().rows() && node < 0; ++l)
      if (clickable(*view_, l) && symmetry->counterpart[static_cast<size_t>(l)] != l) node = l;
    QVERIFY(node >= 0);
    const int counterpart = symmetry->counterpart[static_cast<size_t>(node)];
    const Eigen::Vector3d node_start = edit_->shownNodes().row(node).transpose();
    const Eigen::Vector3d counterpart_start = edit_->shownNodes().row(counterpart).transpose();
    const QPoint from = view_->nodeScreenPosition(node);
    click(view_, from);
    drag(view_, from, from + QPoint(20, -15), Qt::NoModifier);
    QVERIFY(settle(edit_));
    const auto& handles = edit_->state().handles();
    QVERIFY(handles.count(node) && handles.count(counterpart));
    // The counterpart's target moved by the mirrored displacement.
    const Eigen::Vector3d moved = handles.at(node) - node_start;
    const Eigen::Vector3d mirrored = handles.at(counterpart) - counterpart_start;
    QVERIFY(moved.norm() > 0);
    QVERIFY2((mirrored - symmetry->plane.reflect_direction(moved)).norm() < 1e-6 * (1 + moved.norm()),
             qPrintable(QString("moved %1, mirrored %2").arg(moved.norm()).arg(mirrored.norm())));
    // Pinning the node pins its counterpart too; one undo step each, and undo takes both back.
    edit_->state().select({node}, SelectionMode::Replace);
    edit_->pinSelected();
    QVERIFY(edit_->state().pins().count(node) && edit_->state().pins().count(counterpart));
    edit_->undoStack()->undo();
    QVERIFY(!edit_->state().pins().count(node) && !edit_->state().pins().count(counterpart));
    // The edit history as an animation: the start pose and the pose after the drag (the pin moved
    // no pose); a PC2 cache of that many frames with the model's vertex count.
    const std::vector<Pose> history = edit_->historyPoses();
    QVERIFY(history.size() >= 2);
    QVERIFY(history.back() == edit_->state().pose());
    const QString cache = dir_.filePath("history.pc2");
    ExportJob* job = window_->exportEditHistoryAs(cache, ExportChoices{}, false);
    QVERIFY(job);
    QSignalSpy finished(job, &ExportJob::finished);
    QVERIFY(finished.wait(30000));
    const PointCache read = read_pc2(cache.toStdString());
    QCOMPARE(static_cast<size_t>(read.frames.size()), history.size());
    QCOMPARE(static_cast<int>(read.frames.front().rows()), static_cast<int>(view_->positions().rows()));
    edit_->undoStack()->undo();  // the drag
    QVERIFY(!edit_->state().handles().count(node) && !edit_->state().handles().count(counterpart));
    QVERIFY(settle(edit_));
    settings.mirror.reset();
    edit_->setSolver(settings);
    QVERIFY(status->text().isEmpty());
  }

  // Found by --monkey (issue 31, seed 2): Cancel solve (Esc) right after an undo dropped the undo's
  // evaluation, and the view kept the previous pose while the sliders and the edit had the undone one.
  void cancelRightAfterAnUndoStillShowsTheUndonePose() {
    for (int k = 0; k < 5; ++k) {
      window_->latentPanel()->setValue(2, 0.3f * static_cast<float>(k + 1));
      QVERIFY(settle(edit_));
      edit_->undoStack()->undo();
      edit_->cancelSolve();
      QVERIFY(settle(edit_));
      QVERIFY(edit_->shownPose() == edit_->state().pose());
      QVERIFY(window_->latentPanel()->latent() == edit_->state().pose().latent);
      const Vertices expected = evaluate_pose(window_->session()->model(), edit_->state().pose()).vertices;
      QVERIFY((view_->positions() - expected).cwiseAbs().maxCoeff() < 1e-9);
    }
  }

  // Found by --monkey 10000 seed 2 (action 3784): a test sample's reconstruction was adopted while
  // a drag's solve still ran; Cancel then ended the drag on its own pose (or where it began) under
  // the sample's view, and the sample's latent was lost.
  void aLatentAdoptedWhileADragSolvesIsTheLastWord() {
    QVERIFY(settle(edit_));
    const int node = top_node(*view_);
    QVERIFY(node >= 0);
    const Vertices& shown = view_->positions();
    const double diagonal = (shown.colwise().maxCoeff() - shown.colwise().minCoeff()).norm();
    const int steps = edit_->undoStack()->index();
    // The gesture as the view reports it, with no event processed in between: the drag's solve is
    // still running when the sample's latent comes.
    emit view_->selectionDragStarted(node);
    emit view_->selectionDragMoved(Eigen::Vector3d(0.05, 0.03, 0.0) * diagonal);
    emit view_->selectionDragFinished();
    QVERIFY(edit_->busy());
    std::vector<float> sample = edit_->state().pose().latent;
    sample[1] += 0.5f;
    edit_->adoptLatent(sample, "Show test sample 3");
    edit_->cancelSolve();
    QVERIFY(settle(edit_));
    QVERIFY(!edit_->busy());
    QVERIFY(edit_->state().pose().latent == sample);
    QVERIFY(edit_->shownPose() == edit_->state().pose());
    QVERIFY(window_->latentPanel()->latent() == sample);
    const Vertices expected = evaluate_pose(window_->session()->model(), edit_->state().pose()).vertices;
    QVERIFY((view_->positions() - expected).cwiseAbs().maxCoeff() < 1e-9);
    QVERIFY(edit_->undoStack()->index() > steps);  // the sample is an undo step (and the drag, if it showed a result)
    while (edit_->undoStack()->index() > steps) {
      edit_->undoStack()->undo();
      QVERIFY(settle(edit_));
    }
  }

  // Found by --monkey (issue 31, seed 2, action 3992): an undo and a redo in quick succession came
  // back to the pose on screen while the undo's evaluation was in flight; that evaluation then
  // drew the undone pose over the edit's.
  void undoThenRedoAtOnceEndsOnTheRedonePose() {
    window_->latentPanel()->setValue(3, 0.7f);
    QVERIFY(settle(edit_));
    for (int k = 0; k < 5; ++k) {
      edit_->undoStack()->undo();
      edit_->undoStack()->redo();
      QVERIFY(settle(edit_));
      QVERIFY(edit_->shownPose() == edit_->state().pose());
      const Vertices expected = evaluate_pose(window_->session()->model(), edit_->state().pose()).vertices;
      QVERIFY((view_->positions() - expected).cwiseAbs().maxCoeff() < 1e-9);
    }
  }

  // Found by --monkey (issue 31): a session whose latent is 3e38 in every dimension opened and drew
  // a mesh of NaNs; sessions that no model can show are refused naming the file, the edit kept.
  void sessionsNoModelCanShowAreRefusedNamingTheFile() {
    QTemporaryDir dir;
    EditingSession session;
    session.bundle_path = MainWindow::shippedModelPath("hand-demea-8.demea").toStdString();
    session.edit.pose.latent.assign(8, 3.0e38f);
    const std::string huge = dir.filePath("huge.demea-session").toStdString();
    save_session(huge, session);
    session.edit.pose.latent.assign(8, 0.5f);
    session.edit.pins[999999] = Eigen::Vector3d::Zero();
    const std::string pins = dir.filePath("pins.demea-session").toStdString();
    save_session(pins, session);
    session.edit.pins.clear();
    session.keyframes.push_back({1.0, Pose{std::vector<float>(8, -3.0e38f), std::nullopt}});
    const std::string keys = dir.filePath("keys.demea-session").toStdString();
    save_session(keys, session);
    for (const std::string& path : {huge, pins, keys}) {
      const std::vector<float> before = edit_->state().pose().latent;
      QVERIFY(!window_->openSession(QString::fromStdString(path)));
      QVERIFY2(window_->lastError().contains(QString::fromStdString(path)), qPrintable(window_->lastError()));
      QVERIFY(edit_->state().pose().latent == before || edit_->state().pose().latent == window_->session()->meanLatent());
      QVERIFY(view_->positions().allFinite());
    }
  }

  // Found by --monkey (issue 31): 629 nodes box-selected and dragged drew 629 residual labels, and
  // the drag's frames blocked the event loop for up to 0.9 s each on the software renderer; only
  // the largest residuals are labelled now.
  void aDragOfHundredsOfNodesLabelsOnlyTheLargestResiduals() {
    EditOverlay overlay(view_->renderer());
    const Vertices nodes = Vertices::Random(300, 3);
    EditMarkers markers;
    for (int l = 0; l < 300; ++l)
      markers.handles.push_back({l, Eigen::Vector3d(nodes.row(l).transpose()) + Eigen::Vector3d(0.001 * l, 0, 0), 0.001 * l});
    overlay.show(nodes, markers, 0.01);
    QCOMPARE(overlay.labelCount(), static_cast<int>(EditOverlay::kMaxResidualLabels));
    markers.handles.resize(5);
    overlay.show(nodes, markers, 0.01);
    QCOMPARE(overlay.labelCount(), 5);
  }

  void crashRecoveryOffersTheAutosaveAfterSigkill() {
    for (const QString& stale : SessionManager::pendingRecoveries()) SessionManager::discard(stale);
    QProcess child;
    child.setProcessChannelMode(QProcess::ForwardedErrorChannel);
    child.start(QCoreApplication::applicationFilePath(), {"--crash-child"});
    QVERIFY(child.waitForStarted(10000));
    QByteArray line;
    QElapsedTimer timer;
    timer.start();
    while (!line.startsWith("AUTOSAVED") && timer.elapsed() < 60000) {
      if (child.canReadLine()) line = child.readLine();
      else child.waitForReadyRead(200);
      QVERIFY2(child.state() == QProcess::Running, "the child ended before it autosaved");
    }
    QVERIFY2(line.startsWith("AUTOSAVED"), "the child did not autosave in time");
    child.kill();  // SIGKILL: no clean shutdown
    QVERIFY(child.waitForFinished(10000));
    QCOMPARE(child.exitStatus(), QProcess::CrashExit);
    const auto expected = nlohmann::json::parse(line.mid(10).toStdString());

    const QStringList pending = SessionManager::pendingRecoveries();
    QCOMPARE(pending.size(), 1);
    // A fresh Studio offers Restore or Discard; the test answers Restore.
    window_.reset();
    window_ = open_demo_window();
    QVERIFY(window_);
    edit_ = window_->editController();
    bool offered = false;
    QTimer::singleShot(300, [&offered] {
      for (QWidget* widget : QApplication::topLevelWidgets())
        if (auto* box = qobject_cast<QMessageBox*>(widget); box && box->objectName() == "recoveryOffer") {
          offered = true;
          for (QAbstractButton* button : box->buttons())
            if (button->text() == QObject::tr("Restore")) button->click();
        }
    });
    QVERIFY(window_->offerRecovery());
    QVERIFY(offered);
    QVERIFY(settle(edit_));
    QCOMPARE(edit_->state().pose().latent, expected.at("latent").get<std::vector<float>>());
    QCOMPARE(edit_->state().pins().size(), expected.at("pins").size());
    const auto& pin = expected.at("pins").at(0);
    const Eigen::Vector3d held(pin[1].get<double>(), pin[2].get<double>(), pin[3].get<double>());
    QVERIFY((edit_->state().pins().at(pin[0].get<int>()) - held).norm() < 1e-9);
    QVERIFY(window_->isWindowModified());
    QVERIFY(SessionManager::pendingRecoveries().isEmpty());  // restored: the offer is not repeated
    // The undo history came back too (issue 31): the pin and the latent change, each undoable.
    QUndoStack* stack = edit_->undoStack();
    QCOMPARE(stack->count(), 2);
    QCOMPARE(stack->index(), 2);
    stack->undo();
    QVERIFY(settle(edit_));
    QCOMPARE(edit_->state().pins().size(), expected.at("pins").size());
    QVERIFY(edit_->state().pose().latent != expected.at("latent").get<std::vector<float>>());
    stack->undo();
    QVERIFY(settle(edit_));
    QVERIFY(edit_->state().pins().empty());
    QCOMPARE(edit_->state().pose().latent, window_->session()->meanLatent());
  }

  void cleanupTestCase() { window_.reset(); }
};

int main(int argc, char** argv) {
  return demea::studio::run_studio_tests<EditingTest>(argc, argv, [&] {
    QApplication::setApplicationName("demea-studio-editing-test");
    QApplication::setOrganizationName("DEMEA");
    return argc > 1 && QString(argv[1]) == "--crash-child" ? run_crash_child() : -1;
  });
}

#include "editing_test.moc"
