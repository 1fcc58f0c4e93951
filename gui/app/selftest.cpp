// --selftest mode of demea-studio.
#include <QApplication>
#include <QAction>
#include <QDir>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QSlider>
#include <QTimer>
#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <numeric>
#include <vector>

#include "decode_worker.hpp"
#include "demea/mesh_io.hpp"
#include "heatmap_panel.hpp"
#include "latent_panel.hpp"
#include "main_window.hpp"
#include "mesh_view.hpp"
#include "studio_cli.hpp"

namespace demea::studio {

namespace {

QString default_mesh_path() {
  return QString(DEMEA_STUDIO_RESOURCE_DIR) + "/hand/generic-hand-left.glb";
}

// Processes events until `done` holds or `ms` pass; returns done().
bool wait_until(const std::function<bool()>& done, int ms) {
  QElapsedTimer timer;
  timer.start();
  while (!done() && timer.elapsed() < ms) QApplication::processEvents(QEventLoop::AllEvents, 5);
  return done();
}

void settle(int ms) { wait_until([] { return false; }, ms); }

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
  void shot(const QString& name) {
    settle(100);
    const QString path = dir.filePath(name + ".png");
    check(window.grab().save(path), "screenshot " + path.toStdString());
  }
};

}  // namespace

int run_selftest(const QString& out_dir, const QString& file) {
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
    latent->resetAll();
    wait_until([&] { return !window.decodeWorker()->busy(); }, 10000);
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
  t.check(window.exportMesh(exported) && load_mesh(exported.toStdString()).num_vertices() == window.view()->vertexCount(),
          "export OBJ and read it back");
  t.check(!window.openFile(t.dir.filePath("missing.demea")) && window.view()->hasMesh(),
          "bad bundle path refused, document kept");
  std::cout << (t.failures == 0 ? "selftest passed\n" : "selftest FAILED\n");
  return t.failures == 0 ? 0 : 1;
}

}  // namespace demea::studio
