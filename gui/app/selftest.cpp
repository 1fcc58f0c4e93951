// --selftest mode of demea-studio.
#include <QApplication>
#include <QAction>
#include <QDir>
#include <QDockWidget>
#include <QFileInfo>
#include <QMouseEvent>
#include <QSlider>
#include <QTimer>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <numeric>
#include <optional>
#include <vector>

#include <QTabWidget>

#include "workers/decode_worker.hpp"
#include "demea/core/latent_ops.hpp"
#include "demea/io/sequence_io.hpp"
#include "panels/sample_picker.hpp"
#if DEMEA_STUDIO_WITH_MODEL
#include "views/comparison_window.hpp"
#include "editing/edit_controller.hpp"
#include "panels/interpolation_panel.hpp"
#include "panels/latent_map_panel.hpp"
#include "views/latent_map_view.hpp"
#include "panels/transfer_panel.hpp"
#endif
#include "demea/io/gltf.hpp"
#include "demea/data/generators.hpp"
#include "demea/core/install_paths.hpp"
#include "demea/io/mesh_io.hpp"
#include "event_wait.hpp"
#include "panels/heatmap_panel.hpp"
#include "panels/latent_panel.hpp"
#include "main_window.hpp"
#include "views/mesh_view.hpp"
#include "model_session.hpp"
#include "studio_cli.hpp"

namespace demea::studio {

namespace {

QString default_mesh_path() {
  return QString::fromStdString(default_hand_asset_path());
}

// The shown mesh scaled by 1.02 about its centroid: a ground truth with a known, non-zero error.
TriMesh scaled_copy(const Vertices& V, const Faces& F) {
  const Eigen::RowVector3d centroid = V.colwise().mean();
  Vertices W = V;
  for (Eigen::Index i = 0; i < W.rows(); ++i) W.row(i) = centroid + 1.02 * (V.row(i) - centroid);
  return TriMesh{W, F};
}

struct SelfTest {
  MainWindow& window;
  QDir dir;
  int failures = 0;

  void check(bool ok, const std::string& step) {
    std::cout << (ok ? "ok   " : "FAIL ") << step << "\n";
    if (!ok) ++failures;
  }
  void shot(const QString& name, QWidget* widget = nullptr) {
    // Screenshots show what a user sees once the views settle: full-resolution frames.
    QWidget* target = widget ? widget : &window;
    for (VtkGlWidget* view : target->findChildren<VtkGlWidget*>()) view->finishQuickFrames();
    settle(150);
    const QString path = dir.filePath(name + ".png");
    // Quality 0: the strongest PNG compression, screenshots stay small enough for the docs.
    check(grab_with_views(target).save(path, "PNG", 0), "screenshot " + path.toStdString());
  }
};

#if DEMEA_STUDIO_WITH_MODEL
void send_drag(QWidget* view, const QPoint& from, const QPoint& to) {
  const auto send = [&](QEvent::Type type, const QPoint& at, Qt::MouseButtons buttons) {
    QMouseEvent event(type, QPointF(at), view->mapToGlobal(QPointF(at)), type == QEvent::MouseMove ? Qt::NoButton : Qt::LeftButton,
                      buttons, Qt::NoModifier);
    QApplication::sendEvent(view, &event);
  };
  send(QEvent::MouseButtonPress, from, Qt::LeftButton);
  for (int k = 1; k <= 8; ++k) {
    send(QEvent::MouseMove, from + (to - from) * k / 8, Qt::LeftButton);
    settle(20);
  }
  send(QEvent::MouseButtonRelease, to, Qt::NoButton);
}

// The ED node drawn farthest from the view's centre (a hand or a foot of a character, a fingertip
// of the hand) dragged up by a sixth of the view, solved by the chosen solver, then the handles
// cleared.
void drag_an_extremity(SelfTest& t) {
  MainWindow& window = t.window;
  MeshView* view = window.view();
  EditController* edit = window.editController();
  if (!edit || !edit->active()) return;
  view->setHandleMode(true);
  wait_until([&] { return !edit->busy(); }, 10000);
  settle(200);
  if (view->graphNodes().rows() == 0) {  // CA, MCA, FCA: no ED graph to drag
    std::cout << "note: the model has no ED graph; no node is dragged\n";
    view->setHandleMode(false);
    return;
  }
  const QRect inside = view->rect().adjusted(20, 20, -20, -20);
  int node = -1, farthest = -1;
  for (int l = 0; l < view->graphNodes().rows(); ++l) {
    const QPoint at = view->nodeScreenPosition(l);
    const int distance = (at - view->rect().center()).manhattanLength();
    if (inside.contains(at) && distance > farthest) node = l, farthest = distance;
  }
  t.check(node >= 0, "an ED node on screen to drag");
  if (node < 0) return;
  const Vertices before = view->positions();
  const QPoint from = view->nodeScreenPosition(node);
  send_drag(view, from, from - QPoint(0, view->height() / 6));
  t.check(wait_until([&] { return !edit->busy(); }, 60000) && (view->positions() - before).norm() > 0,
          "a drag on an ED node moves the mesh");
  t.shot("02-drag");
  edit->clearHandles();
  wait_until([&] { return !edit->busy(); }, 10000);
  view->setHandleMode(false);
}
#endif

}  // namespace

#if DEMEA_STUDIO_WITH_MODEL
void exercise_model_panels(SelfTest& t, const QString& dataset_dir);

// An image-to-mesh bundle with --image PNG or --image-sequence DIR: the input beside its
// reconstruction and, when the image set knows it, the ground truth's heatmap.
void exercise_image_view(SelfTest& t, const QString& image, bool sequence) {
  MainWindow& window = t.window;
  for (QAction* action : window.findChildren<QAction*>())
    if (action->text().contains("wireframe", Qt::CaseInsensitive) || action->text().contains("ghost", Qt::CaseInsensitive))
      action->setChecked(false);
  const bool started = sequence ? window.openImageSequence(image) : window.openImage(image);
  t.check(started, "open image " + image.toStdString());
  t.check(started && wait_until([&] { return !window.encodingImages(); }, 120000) && window.imageFrames() &&
              !window.imageLatents().empty(),
          "image encoded in the background");
  wait_until([&] { return !window.editController()->busy(); }, 10000);
  settle(300);
  window.view()->setCameraPreset(CameraPreset::Front);
  window.dock("inputImageDock")->raise();
  window.dock("heatmapDock")->raise();
  t.shot("12-image-view");
}
#endif

int run_selftest(const QString& out_dir, const QString& file, const QString& dataset_dir, const QString& image,
                 bool image_sequence) {
  if (!QDir().mkpath(out_dir)) {
    std::cerr << out_dir.toStdString() << ": cannot create the folder\n";
    return 1;
  }
  MainWindow window;
  window.setHeadless(true);
  window.resize(1400, 900);
  window.show();
  SelfTest t{window, QDir(out_dir)};
  settle(300);

  const QString document = !file.isEmpty() ? file : MainWindow::demoModelPath();
  if (document.isEmpty() || !document.endsWith(".demea")) {
    std::cout << "note: no demo model installed; the latent panel cannot be exercised\n";
    if (document.isEmpty()) t.check(false, "demo model present under resources/models");
  }
  const QString mesh_file = document.isEmpty() ? default_mesh_path() : document;
  t.check(window.openFile(mesh_file), "open " + mesh_file.toStdString());
  // A session's latent is decoded, and its handles solved, after the bundle's first mesh is shown.
  if (window.hasModel()) {
    wait_until([&] { return !window.decodeWorker()->busy(); }, 10000);
#if DEMEA_STUDIO_WITH_MODEL
    wait_until([&] { return !window.editController()->busy(); }, 30000);
    wait_until([&] { return !window.decodeWorker()->busy(); }, 10000);
#endif
  }
  t.check(window.view()->hasMesh(), "mesh shown");
  t.shot("01-view");

  if (window.hasModel()) {
    LatentPanel* latent = window.latentPanel();
    const long long before = window.decodeWorker()->decodesRun();
    QSlider* slider = latent->slider(0);
    slider->setValue(slider->maximum() * 9 / 10);
    t.check(wait_until([&] { return window.decodeWorker()->decodesRun() > before && !window.decodeWorker()->busy(); }, 10000),
            "slider move decodes a new mesh");
    latent->randomSample();
    wait_until([&] { return !window.decodeWorker()->busy(); }, 10000);
    t.shot("02-latent");
    latent->randomSample();
    wait_until([&] { return !window.decodeWorker()->busy(); }, 10000);
    t.shot("02-latent-second");
    latent->resetAll();
    wait_until([&] { return !window.decodeWorker()->busy(); }, 10000);
#if DEMEA_STUDIO_WITH_MODEL
    drag_an_extremity(t);
#endif
  }

  HeatmapPanel* heatmap = window.heatmapPanel();
  window.dock("heatmapDock")->raise();
  bool referenced = false;
  try {
    heatmap->setReference(scaled_copy(window.view()->positions(), window.view()->faces()), "scaled copy (1.02x)");
    referenced = true;
  } catch (const std::exception& e) {
    std::cout << e.what() << "\n";
  }
  t.check(referenced && window.view()->hasScalars() && heatmap->stats().max > 0, "heatmap against a ground truth");
  t.shot("03-heatmap");

  // A ground truth of another topology must be refused without closing anything.
  bool refused = false;
  try {
    TriMesh other{window.view()->positions().topRows(3), Faces(1, 3)};
    other.F << 0, 1, 2;
    heatmap->setReference(other, "three vertices");
  } catch (const std::exception&) {
    refused = true;
  }
  t.check(refused && heatmap->hasReference(), "other topology refused, previous ground truth kept");

  for (const char* name : {"wireframe", "ghost"}) {
    for (QAction* action : window.findChildren<QAction*>())
      if (action->text().contains(name, Qt::CaseInsensitive)) action->setChecked(true);
  }
  window.view()->setCameraPreset(CameraPreset::Iso);
  t.shot("04-wireframe-ghost-iso");
  const QString exported = t.dir.filePath("exported.obj");
  t.check(window.exportMesh(exported) && load_mesh(exported.toStdString(), template_vertex_order()).num_vertices() == window.view()->vertexCount(),
          "export OBJ and read it back");
  t.check(!window.openFile(t.dir.filePath("missing.demea")) && window.view()->hasMesh(),
          "bad bundle path refused, document kept");
#if DEMEA_STUDIO_WITH_MODEL
  if (!image.isEmpty()) exercise_image_view(t, image, image_sequence);
  if (window.hasModel()) exercise_model_panels(t, dataset_dir);
#else
  if (!image.isEmpty()) t.check(false, "images need the model library");
#endif
  std::cout << (t.failures == 0 ? "selftest passed\n" : "selftest FAILED\n");
  return t.failures == 0 ? 0 : 1;
}

#if DEMEA_STUDIO_WITH_MODEL
namespace {

// Disconnects when the scope ends, so a lambda never outlives the locals it captures.
struct ScopedConnection {
  QMetaObject::Connection connection;
  ~ScopedConnection() { QObject::disconnect(connection); }
};

bool same_positions(const Vertices& a, const Vertices& b, double tolerance) {
  return a.rows() == b.rows() && a.rows() > 0 && (a - b).cwiseAbs().maxCoeff() <= tolerance;
}

void exercise_interpolation(SelfTest& t, const QString& a, const QString& b) {
  MainWindow& window = t.window;
  InterpolationPanel* panel = window.interpolationPanel();
  window.dock("interpolationDock")->raise();
  int strips = 0;
  const ScopedConnection on_strip{QObject::connect(panel, &InterpolationPanel::stripReady, &window, [&] { ++strips; })};
  t.check(panel->source()->chooseMesh(a) && panel->target()->chooseMesh(b), "interpolation endpoints from mesh files");
  t.check(wait_until([&] { return strips > 0 && !panel->busy(); }, 20000), "interpolation strip decoded");
  const int n = window.view()->vertexCount();
  t.check(panel->stripView()->vertexCount() == InterpolationPanel::kStripMeshes * n, "strip shows 6 meshes");
  panel->setAlpha(0.5);
  const Latent expected = lerp_latent(panel->latentAt(0), panel->latentAt(1), 0.5);
  t.check(window.latentPanel()->latent() == expected, "alpha 0.5 puts I(0.5) into the latent panel");
  wait_until([&] { return !window.decodeWorker()->busy(); }, 10000);
  panel->setFrameCount(5);
  panel->setPlaying(true);
  settle(300);
  t.check(panel->playing(), "interpolation plays");
  panel->setPlaying(false);
  t.shot("05-interpolation");
  std::optional<QStringList> exported;
  const ScopedConnection on_export{QObject::connect(panel, &InterpolationPanel::exported, &window,
                                                    [&](const QStringList& paths) { exported = paths; })};
  const QString dir = t.dir.filePath("interpolation");
  panel->exportSequence(dir);
  t.check(wait_until([&] { return exported.has_value(); }, 20000) && exported->size() == 5,
          "interpolation exports 5 numbered OBJ files");
  if (exported && !exported->isEmpty()) {
    // Frame 0 of the export is the strip's first mesh: both decode the source latent.
    const TriMesh first = load_mesh(exported->first().toStdString(), template_vertex_order());
    // Batches of different sizes round differently in float: 1e-3 units (1 micrometre for mm).
    t.check(same_positions(first.V, panel->stripView()->positions().topRows(n), 1e-3),
            "exported frame 0 equals the strip's alpha = 0 mesh");
  }
  exported.reset();
  const QString glb = t.dir.filePath("interpolation.glb");
  panel->exportSequence(glb);
  t.check(wait_until([&] { return exported.has_value(); }, 20000) && exported->size() == 1,
          "interpolation exports one animated glTF file");
  if (exported && !exported->isEmpty()) {
    // Assimp reads the base mesh (frame 0); glTF is in metres.
    const TriMesh base = load_mesh(exported->first().toStdString(), template_vertex_order());
    const double metres = units_to_metres(window.session()->info().units);
    t.check(base.num_vertices() == n && same_positions(base.V / metres, panel->stripView()->positions().topRows(n), 1e-2),
            "the glTF base mesh is frame 0 in metres");
  }
}

void exercise_transfer(SelfTest& t, const QStringList& source, const QString& target) {
  MainWindow& window = t.window;
  TransferPanel* panel = window.transferPanel();
  window.dock("transferDock")->raise();
  t.check(panel->chooseSourceFiles(source) && panel->sourceFrameCount() == source.size(), "transfer source from files");
  t.check(panel->target()->chooseMesh(target), "transfer target from a file");
  int done = 0;
  const ScopedConnection on_done{QObject::connect(panel, &TransferPanel::transferred, &window, [&] { ++done; })};
  panel->transfer();
  t.check(wait_until([&] { return done > 0 && !panel->busy(); }, 30000) &&
              static_cast<int>(panel->result().size()) == source.size(),
          "transfer decodes one frame per source frame");
  if (panel->result().size() >= 2)
    t.check(!same_positions(panel->result().front(), panel->result().back(), 1e-9), "transferred frames move");
  panel->showFrame(static_cast<int>(panel->result().size()) - 1);
  t.shot("06-transfer");
}

void exercise_comparison(SelfTest& t, const QString& bundle, const QString& input, const QString& dataset_dir) {
  MainWindow& window = t.window;
  QStringList bundles{bundle};
  // Shipped bundles are named DATASET-MODEL-LATENT: compare those trained on the same dataset.
  const QString dataset_prefix = QFileInfo(bundle).completeBaseName().section('-', 0, 0) + "-";
  for (const QString& name : QDir(QFileInfo(bundle).absolutePath()).entryList({dataset_prefix + "*.demea"}, QDir::Files, QDir::Name))
    if (bundles.size() < 4 && QFileInfo(QDir(QFileInfo(bundle).absolutePath()).filePath(name)) != QFileInfo(bundle))
      bundles << QDir(QFileInfo(bundle).absolutePath()).filePath(name);
  if (bundles.size() == 1) bundles << bundle;  // the same bundle twice still exercises the grid
  int added = 0;
  for (const QString& path : bundles) added += window.addBundleToComparison(path) ? 1 : 0;
  ComparisonWindow* comparison = window.comparisonWindow();
  comparison->resize(1200, 800);
  t.check(added >= 2, "comparison holds " + std::to_string(added) + " bundles");
  int reconstructed = 0;
  const ScopedConnection on_reconstructed{
      QObject::connect(comparison, &ComparisonWindow::reconstructed, &window, [&] { ++reconstructed; })};
  t.check(comparison->input()->chooseMesh(input), "comparison input from a file");
  t.check(wait_until([&] { return reconstructed > 0 && !comparison->busy(); }, 30000), "every bundle reconstructs the input");
  double highest = 0;
  for (int i = 0; i < comparison->bundleCount(); ++i) highest = std::max(highest, comparison->inputStats(i).max);
  t.check(std::abs(highest - comparison->sharedRange()) < 1e-12 && comparison->view(0)->hasScalars(),
          "heatmaps share the largest error as their range");
  t.shot("07-comparison", comparison);
  comparison->tabs()->setCurrentIndex(2);
  t.shot("08-comparison-histogram", comparison);
  comparison->tabs()->setCurrentIndex(3);
  t.shot("09-training-curves", comparison);
  if (dataset_dir.isEmpty()) {
    std::cout << "note: no --dataset given; test-split evaluation not exercised\n";
    return;
  }
  int evaluated = 0;
  const ScopedConnection on_evaluated{QObject::connect(comparison, &ComparisonWindow::evaluated, &window, [&] { ++evaluated; })};
  t.check(comparison->evaluateTestSplit(true), "evaluation starts");
  t.check(wait_until([&] { return evaluated > 0; }, 300000) && comparison->table().has_value(),
          "test-split evaluation of every bundle");
  const QString table = t.dir.filePath("table.md");
  t.check(comparison->saveTable(table) && QFileInfo(table).size() > 0, "table saved as Markdown");
  t.shot("10-test-split-table", comparison);
}

// The Latent map dock: encodes the open dataset, hovers a sample, clicks another, shows the map.
void exercise_latent_map(SelfTest& t) {
  MainWindow& window = t.window;
  LatentMapPanel* panel = window.latentMapPanel();
  QDockWidget* dock = window.dock("latentMapDock");
  dock->show();
  dock->raise();
  // The map gets the whole right column for its screenshot, and the 3D view the height.
  const QStringList beside = {"heatmapDock", "testSetDock", "interpolationDock", "transferDock", "keyframesDock"};
  for (const QString& name : beside) window.dock(name)->hide();
  window.resizeDocks({dock}, {620}, Qt::Horizontal);
  t.check(panel->computeMap() && wait_until([&] { return panel->hasMap() && !panel->busy(); }, 300000),
          "latent map of the dataset's training and test samples");
  if (!panel->hasMap()) return;
  const LatentMap& map = *panel->data().map;
  LatentMapView* view = panel->view();
  panel->setColoring(LatentMapPanel::Coloring::Clip);
  const int clicked = map.nearest_point(map.bounds().center() + map.bounds().sizes().cwiseProduct(Eigen::Vector2d(0.2, 0.1)));
  QMouseEvent press(QEvent::MouseButtonPress, view->toScreen(map.point(clicked)), view->mapToGlobal(view->toScreen(map.point(clicked))),
                    Qt::LeftButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(view, &press);
  QMouseEvent release(QEvent::MouseButtonRelease, press.position(), press.globalPosition(), Qt::LeftButton, Qt::NoButton, Qt::NoModifier);
  QApplication::sendEvent(view, &release);
  t.check(window.latentPanel()->latent() == map.latent(clicked), "clicking a sample decodes its latent");
  wait_until([&] { return !window.decodeWorker()->busy(); }, 10000);
  const int hovered = map.nearest_point(map.bounds().center() - map.bounds().sizes().cwiseProduct(Eigen::Vector2d(0.15, 0.05)));
  const QPointF pixel = view->toScreen(map.point(hovered));
  QMouseEvent move(QEvent::MouseMove, pixel, view->mapToGlobal(pixel), Qt::NoButton, Qt::NoButton, Qt::NoModifier);
  QApplication::sendEvent(view, &move);
  t.check(wait_until([&] { return view->hoveredIndex() == hovered && !view->hoverThumbnail().isNull(); }, 5000),
          "hovering a sample shows its label and thumbnail");
  window.heatmapPanel()->clearReference();  // the heatmap compared test sample 0 with another pose
  // A path drawn with Shift+drag from the clicked sample towards the hovered one.
  const QPointF from = view->toScreen(map.point(clicked)) + QPointF(0, -40), to = pixel + QPointF(-30, 50);
  for (int i = 0; i <= 10; ++i) {
    const QPointF at = from + (to - from) * (i / 10.0) + QPointF(0, 25 * std::sin(i * 0.6));
    const QEvent::Type type = i == 0 ? QEvent::MouseButtonPress : i == 10 ? QEvent::MouseButtonRelease : QEvent::MouseMove;
    QMouseEvent event(type, at, view->mapToGlobal(at), type == QEvent::MouseMove ? Qt::NoButton : Qt::LeftButton,
                      type == QEvent::MouseButtonRelease ? Qt::NoButton : Qt::LeftButton, Qt::ShiftModifier);
    QApplication::sendEvent(view, &event);
  }
  t.check(panel->pathLatents().size() == static_cast<size_t>(panel->pathFrames()), "a drawn path gives one latent per frame");
  QApplication::sendEvent(view, &move);
  for (QAction* action : window.findChildren<QAction*>())
    if (action->text().contains("wireframe", Qt::CaseInsensitive)) action->setChecked(false);
  t.shot("11-latent-map");
  for (const QString& name : beside) window.dock(name)->show();
}

}  // namespace

void exercise_model_panels(SelfTest& t, const QString& dataset_dir) {
  MainWindow& window = t.window;
  if (!dataset_dir.isEmpty()) t.check(window.openDataset(dataset_dir), "open dataset " + dataset_dir.toStdString());
  // Endpoints: the mean shape and a random sample, written as OBJ files like a user's meshes.
  LatentPanel* latent = window.latentPanel();
  auto write_current = [&](const QString& name) {
    wait_until([&] { return !window.decodeWorker()->busy(); }, 10000);
    settle(50);
    const QString path = t.dir.filePath(name);
    window.exportMesh(path);
    return path;
  };
  latent->resetAll();
  const QString a = write_current("endpoint-a.obj");
  latent->randomSample();
  latent->randomSample();
  const QString b = write_current("endpoint-b.obj");
  latent->randomSample();
  const QString target = write_current("transfer-target.obj");
  exercise_interpolation(t, a, b);
  QStringList source;
  for (int i = 0; i < 5; ++i) source << sequence_frame_path(t.dir.filePath("interpolation").toStdString(), "interpolation", i).c_str();
  exercise_transfer(t, source, target);
  if (window.dataset()) exercise_latent_map(t);
  else std::cout << "note: no --dataset given; the latent map is not exercised\n";
  exercise_comparison(t, window.documentPath(), a, dataset_dir);
}
#endif

}  // namespace demea::studio
