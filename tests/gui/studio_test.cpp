// DEMEA Studio under a virtual X server: real widgets, real rendering, real engine calls.
#include <QAction>
#include <QApplication>
#include <QScreen>
#include <QSignalSpy>
#include <QSlider>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QToolButton>
#include <QtTest>
#include <atomic>
#include <chrono>
#include <set>
#include <thread>
#include <vtkCamera.h>

#include "workers/decode_worker.hpp"
#include "idle_memory_release.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/geometry/metrics.hpp"
#include "panels/heatmap_panel.hpp"
#include "image_compare.hpp"
#include "panels/latent_panel.hpp"
#include "main_window.hpp"
#include "views/mesh_view.hpp"
#include "studio_application.hpp"
#include "studio_cli.hpp"
#include "studio_test_main.hpp"
#include "test_meshes.hpp"

using namespace demea;
using namespace demea::studio;
namespace meshes = demea::testing;
namespace images = demea::studio::testing;

namespace {

TriMesh scaled(const TriMesh& mesh, double factor) {
  TriMesh out = mesh;
  out.V *= factor;
  return out;
}

// Shows the view at the size the baselines were made at; false when the window never appears.
bool show_at_test_size(MeshView& view) {
  view.resize(480, 360);
  view.show();
  return QTest::qWaitForWindowExposed(&view);
}

QImage render(MeshView& view) {
  QTest::qWait(50);
  return view.grabFullResolution();
}

}  // namespace

class StudioTest : public QObject {
  Q_OBJECT
 private:
  QTemporaryDir dir_;
  QString write_mesh(const QString& name, const TriMesh& mesh) {
    const QString path = dir_.filePath(name);
    save_mesh(path.toStdString(), mesh);
    return path;
  }

 private slots:
  void initTestCase() {
    QStandardPaths::setTestModeEnabled(true);
    QVERIFY(dir_.isValid());
  }

  void viewRendersShadedMeshLikeBaseline() {
    MeshView view;
    QVERIFY(show_at_test_size(view));
    view.setMesh(meshes::lumpy_sphere(3));
    const QImage image = render(view);
    QCOMPARE(image.size(), QSize(480, 360) * view.devicePixelRatio());
    const QString problem = images::check_against_baseline(image, "shaded-sphere");
    QVERIFY2(problem.isEmpty(), qPrintable(problem));
  }

  // Quick frames: half resolution while positions change, picking still hits the same vertex, and
  // a full-resolution frame follows on its own.
  void quickFramesPickTheSameVertexAndSettleToFullResolution() {
    MeshView view;
    QVERIFY(show_at_test_size(view));
    const TriMesh sphere = meshes::lumpy_sphere(3);
    view.setMesh(sphere);
    QTRY_VERIFY_WITH_TIMEOUT(!view.lastFrameWasQuick() && view.framesPainted() > 0, 5000);
    const QPoint centre(240, 180);
    const int full = view.pickVertex(centre);
    QVERIFY(full >= 0);
    view.setPositions(sphere.V);  // what a decoded frame does
    QTRY_VERIFY_WITH_TIMEOUT(view.lastFrameWasQuick(), 5000);
    QCOMPARE(view.renderPixelRatio(), view.devicePixelRatioF() * view.quickScale());
    const int quick = view.pickVertex(centre);
    QVERIFY(quick >= 0);
    QVERIFY((sphere.V.row(quick) - sphere.V.row(full)).norm() < 0.05);  // within a quick pixel
    QTRY_VERIFY_WITH_TIMEOUT(!view.lastFrameWasQuick(), 5000);
    QCOMPARE(view.pickVertex(centre), full);
  }

  // The window system delivers input to the view's native window: clicks, drags and keys made
  // there reach the view's handlers as they do when sent to the widget.
  void inputToTheNativeWindowReachesTheView() {
    MeshView view;
    QVERIFY(show_at_test_size(view));
    view.setMesh(meshes::lumpy_sphere(3));
    QTRY_VERIFY_WITH_TIMEOUT(view.framesPainted() > 0, 5000);
    QWindow* native = view.surfaceWindow();
    QVERIFY(native && native->isExposed());
    QCOMPARE(native->size(), view.size());
    QSignalSpy clicked(&view, &MeshView::vertexClicked);
    const QPoint centre(240, 180);
    QTest::mouseClick(native, Qt::LeftButton, Qt::NoModifier, centre);
    QTRY_COMPARE(clicked.count(), 1);
    QCOMPARE(clicked.at(0).at(0).toInt(), view.pickVertex(centre));
    QCOMPARE(view.focusWidget(), &view);  // a click focuses the view, not the native window

    double before[3], after[3];
    view.camera()->GetPosition(before);
    QTest::mousePress(native, Qt::LeftButton, Qt::NoModifier, centre);
    for (int k = 1; k <= 5; ++k) QTest::mouseMove(native, centre + QPoint(20 * k, 0), 10);
    QTest::mouseRelease(native, Qt::LeftButton, Qt::NoModifier, centre + QPoint(100, 0));
    view.camera()->GetPosition(after);
    QVERIFY2(std::abs(after[0] - before[0]) + std::abs(after[2] - before[2]) > 1e-3, "the drag did not turn the camera");
  }

  // The Ctrl-drag box of a box selection is drawn in the frame (a child widget would sit under the
  // native window) and gone once released.
  void boxSelectionShowsItsBoxInTheFrame() {
    MeshView view;
    QVERIFY(show_at_test_size(view));
    const TriMesh sphere = meshes::lumpy_sphere(2);
    view.setMesh(sphere);
    Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> edges(1, 2);
    edges << 0, 1;
    view.setGraph(sphere.V.topRows(2), edges);
    view.setHandleMode(true);
    const QImage plain = render(view);
    int boxes = 0;
    connect(&view, &MeshView::nodesBoxSelected, this, [&boxes](const std::vector<int>&, bool) { ++boxes; });
    const auto send = [&view](QEvent::Type type, const QPoint& at, Qt::MouseButtons buttons) {
      QMouseEvent event(type, QPointF(at), view.mapToGlobal(QPointF(at)),
                        type == QEvent::MouseMove ? Qt::NoButton : Qt::LeftButton, buttons, Qt::ControlModifier);
      QApplication::sendEvent(&view, &event);
    };
    send(QEvent::MouseButtonPress, QPoint(20, 20), Qt::LeftButton);
    send(QEvent::MouseMove, QPoint(200, 150), Qt::LeftButton);
    const QImage boxed = render(view);
    const QRgb inside_before = plain.pixel(30, 30), inside_now = boxed.pixel(30, 30);
    QVERIFY2(qBlue(inside_now) > qRed(inside_now) && inside_now != inside_before, "no box drawn");
    QCOMPARE(boxed.pixel(300, 300), plain.pixel(300, 300));  // outside the box
    send(QEvent::MouseButtonRelease, QPoint(200, 150), Qt::NoButton);
    QCOMPARE(boxes, 1);
    QVERIFY(images::compare_images(plain, render(view)).changed_fraction < 0.001);
  }

  // What the X server shows in the window is the view's frame: the native window is placed over
  // the widget and its swaps reach the screen.
  void framesReachTheScreen() {
    MeshView view;
    QVERIFY(show_at_test_size(view));
    view.setMesh(meshes::lumpy_sphere(3));
    const QImage frame = render(view);
    QTRY_VERIFY_WITH_TIMEOUT(!view.lastFrameWasQuick() && view.framesPainted() > 0, 5000);
    QTest::qWait(50);
    const QImage screen = view.screen()->grabWindow(view.winId()).toImage().convertToFormat(frame.format());
    QCOMPARE(screen.size(), frame.size());
    QVERIFY(images::compare_images(frame, screen).changed_fraction < 0.001);
  }

  // Screenshots of a whole window include the views' frames.
  void windowGrabsIncludeTheViews() {
    QWidget host;
    auto* view = new MeshView(&host);
    view->setGeometry(40, 30, 320, 240);
    host.resize(400, 300);
    host.show();
    QVERIFY(QTest::qWaitForWindowExposed(&host));
    view->setMesh(meshes::lumpy_sphere(3));
    const QImage frame = render(*view);
    const QImage shot = grab_with_views(&host);
    QCOMPARE(shot.size(), QSize(400, 300) * host.devicePixelRatio());
    const QPoint centre(160, 120);
    QCOMPARE(shot.pixel(QPoint(40, 30) + centre), frame.pixel(centre));
  }

  void wireframeAndCameraPresetsChangeTheImage() {
    MeshView view;
    QVERIFY(show_at_test_size(view));
    view.setMesh(meshes::lumpy_sphere(2));
    const QImage plain = render(view);
    view.setWireframe(true);
    const QImage wire = render(view);
    const double wire_change = images::compare_images(plain, wire).changed_fraction;
    QVERIFY2(wire_change > 0.01, qPrintable(QString::number(wire_change)));
    view.setWireframe(false);
    QVERIFY(images::compare_images(plain, render(view)).changed_fraction < 0.001);
    view.setCameraPreset(CameraPreset::Top);
    QVERIFY(images::compare_images(plain, render(view)).changed_fraction > 0.02);
  }

  void heatmapMatchesEngineErrorsAndBaseline() {
    MeshView view;
    QVERIFY(show_at_test_size(view));
    const TriMesh sphere = meshes::lumpy_sphere(3);
    view.setMesh(sphere);
    HeatmapPanel panel(&view);
    panel.setUnits("mm");
    TriMesh truth = sphere;
    for (Eigen::Index i = 0; i < truth.V.rows(); ++i) truth.V(i, 1) += 0.05 * std::max(0.0, truth.V(i, 0));
    panel.setReference(truth, "sheared");
    const Eigen::VectorXd expected = per_vertex_error(sphere.V, truth.V);
    QCOMPARE(panel.errors().size(), expected.size());
    QVERIFY((panel.errors() - expected).cwiseAbs().maxCoeff() < 1e-12);
    QVERIFY(std::abs(panel.stats().max - expected.maxCoeff()) < 1e-12);
    QVERIFY(panel.statisticsLine().contains("mm"));
    QVERIFY(view.hasScalars());
    const QString problem = images::check_against_baseline(render(view), "heatmap-sphere");
    QVERIFY2(problem.isEmpty(), qPrintable(problem));

    // The artifact measures: the engine's per-vertex maps, with their own units.
    panel.setMeasure(HeatmapMeasure::NormalDeviation);
    const Eigen::VectorXd normals = vertex_normal_deviation(sphere.V, truth.V, truth.F);
    QVERIFY((panel.errors() - normals).cwiseAbs().maxCoeff() < 1e-12);
    QVERIFY(normals.maxCoeff() > 0.1);
    QVERIFY2(panel.statisticsLine().contains("deg"), qPrintable(panel.statisticsLine()));
    panel.setMeasure(HeatmapMeasure::EdgeDistortion);
    QVERIFY((panel.errors() - vertex_edge_distortion(sphere.V, truth.V, truth.F)).cwiseAbs().maxCoeff() < 1e-12);
    panel.setMeasure(HeatmapMeasure::Error);

    // Another topology is refused and the previous ground truth stays.
    bool refused = false;
    try {
      panel.setReference(meshes::icosphere(1), "small");
    } catch (const std::exception&) {
      refused = true;
    }
    QVERIFY(refused);
    QVERIFY(std::abs(panel.stats().max - expected.maxCoeff()) < 1e-12);
  }

  void mainWindowOpensMeshesAndRefusesBadInput() {
    MainWindow window;
    window.setHeadless(true);
    window.resize(1200, 800);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    const TriMesh sphere = meshes::lumpy_sphere(2);
    QVERIFY(window.openFile(write_mesh("sphere.obj", sphere)));
    QCOMPARE(window.view()->vertexCount(), sphere.num_vertices());

    QVERIFY(!window.openFile(dir_.filePath("does-not-exist.ply")));
    QVERIFY(window.lastError().contains("does-not-exist.ply"));
    QCOMPARE(window.view()->vertexCount(), sphere.num_vertices());

    const QString not_a_bundle = write_mesh("fake.obj", sphere);
    QFile::rename(not_a_bundle, dir_.filePath("fake.demea"));
    QVERIFY(!window.openFile(dir_.filePath("fake.demea")));
    QVERIFY(!window.lastError().isEmpty());
    QCOMPARE(window.view()->vertexCount(), sphere.num_vertices());

    QVERIFY(window.loadReference(write_mesh("truth.ply", scaled(sphere, 1.1))));
    QVERIFY(window.heatmapPanel()->stats().max > 0);
    QVERIFY(!window.loadReference(write_mesh("other.obj", meshes::icosphere(1))));
    QVERIFY(window.lastError().contains("same topology"));

    const QString exported = dir_.filePath("exported.ply");
    QVERIFY(window.exportMesh(exported));
    QCOMPARE(load_mesh(exported.toStdString()).num_vertices(), sphere.num_vertices());
  }

  void latentPanelSlidersSpanThreeStdAndWiden() {
    LatentPanel panel;
    LatentStats stats;
    stats.mean = {0.5f, -1.0f};
    stats.std = {0.25f, 2.0f};
    stats.min = {0, -5};
    stats.max = {1, 3};
    panel.setStats(stats);
    QCOMPARE(panel.size(), 2);
    QVERIFY(std::abs(panel.range(0).first - (0.5 - 0.75)) < 1e-6);
    QVERIFY(std::abs(panel.range(1).second - (-1.0 + 6.0)) < 1e-6);
    QSignalSpy spy(&panel, &LatentPanel::latentChanged);
    panel.slider(0)->setValue(panel.slider(0)->maximum());
    QCOMPARE(spy.count(), 1);
    QVERIFY(std::abs(panel.latent()[0] - 1.25f) < 1e-5);
    panel.setValue(1, 20.0f);
    QVERIFY(panel.range(1).second >= 20.0);
    panel.resetAll();
    QCOMPARE(panel.latent(), stats.mean);
  }

  // Every model load rebuilds the rows; their reset buttons share one icon, so Qt's pixmap cache
  // (keyed by the icon) does not gain entries with each load.
  void latentPanelRowsShareOneIconAcrossModelLoads() {
    LatentPanel panel;
    LatentStats stats;
    stats.mean = {0.0f, 0.0f, 0.0f};
    const auto reset_icon_keys = [&panel] {
      std::set<qint64> keys;
      for (const QToolButton* button : panel.findChildren<QToolButton*>()) keys.insert(button->icon().cacheKey());
      return keys;
    };
    panel.setStats(stats);
    const std::set<qint64> first = reset_icon_keys();
    panel.setStats(stats);
    QCOMPARE(first.size(), size_t{1});
    QCOMPARE(reset_icon_keys(), first);
  }

  void decodeWorkerCoalescesAndKeepsTheEventLoopFree() {
    const TriMesh sphere = meshes::icosphere(2);
    std::atomic<int> calls{0};
    // A slow decoder: the latent scales the sphere.
    DecodeWorker worker([&](const std::vector<float>& z) {
      ++calls;
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
      return Vertices(sphere.V * static_cast<double>(z[0]));
    });
    std::vector<float> last;
    QObject::connect(&worker, &DecodeWorker::decoded, &worker,
                     [&](const Vertices&, const std::vector<float>& z, long long, double) { last = z; });
    const auto start = std::chrono::steady_clock::now();
    for (int i = 1; i <= 40; ++i) worker.request({static_cast<float>(i)});
    const double request_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    QVERIFY(request_ms < 20);  // requests never wait for a decode
    QTRY_VERIFY_WITH_TIMEOUT(!worker.busy() && !last.empty() && last[0] == 40.0f, 5000);
    QVERIFY(calls.load() < 10);
    QCOMPARE(worker.decodesRun() + worker.requestsDropped(), 40);
  }

  // The bounded wait that lets a fast decode share the slider's frame: it returns as soon as the
  // worker is idle, and gives up after its timeout for a slow decode without losing the result.
  void decodeWorkerWaitForIdleIsBounded() {
    std::atomic<int> delay_ms{0};
    DecodeWorker worker([&](const std::vector<float>& z) {
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms.load()));
      return Vertices(Vertices::Constant(1, 3, static_cast<double>(z[0])));
    });
    std::vector<float> last;
    QObject::connect(&worker, &DecodeWorker::decoded, &worker,
                     [&](const Vertices&, const std::vector<float>& z, long long, double) { last = z; });
    worker.request({1.0f});
    QVERIFY(worker.waitForIdle(2000));
    worker.deliverPending();
    QCOMPARE(last, std::vector<float>{1.0f});

    delay_ms = 200;
    worker.request({2.0f});
    const auto start = std::chrono::steady_clock::now();
    QVERIFY(!worker.waitForIdle(8));
    const double waited =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    QVERIFY2(waited < 100, qPrintable(QString("waited %1 ms").arg(waited)));
    QTRY_VERIFY_WITH_TIMEOUT(!last.empty() && last[0] == 2.0f, 5000);
  }

  // The release comes once `delay` has passed since the last activity, never sooner, once per
  // burst of activity, and not at all without activity.
  void idleMemoryReleaseWaitsForQuiet() {
    IdleMemoryRelease release;
    release.setDelay(50);
    QElapsedTimer since_last;  // started just before each noteActivity, so it reads no less than the release's own
    std::vector<qint64> quiet_ms_at_release;
    connect(&release, &IdleMemoryRelease::released, this, [&] { quiet_ms_at_release.push_back(since_last.elapsed()); });
    for (int k = 0; k < 10; ++k) {
      since_last.start();
      release.noteActivity();
      QTest::qWait(10);
    }
    // A stall of the machine between two calls may let a release in early; each must still come
    // after 50 ms of quiet.
    QTRY_VERIFY_WITH_TIMEOUT(release.releases() >= 1, 5000);
    const long long releases = release.releases();
    QCOMPARE(quiet_ms_at_release.size(), static_cast<size_t>(releases));
    for (const qint64 quiet_ms : quiet_ms_at_release)
      QVERIFY2(quiet_ms >= 50, qPrintable(QString("released after %1 ms quiet").arg(quiet_ms)));
    QTest::qWait(200);
    QCOMPARE(release.releases(), releases);  // no activity since: nothing to release
  }

  // Studio's application counts the events it delivers on the GUI thread as activity.
  void studioApplicationReleasesAfterItsEvents() {
    auto* application = dynamic_cast<StudioApplication*>(QCoreApplication::instance());
    QVERIFY(application);
    IdleMemoryRelease& release = application->idleMemoryRelease();
    const int delay = release.delay();
    release.setDelay(20);
    const long long before = release.releases();
    QObject receiver;
    QCoreApplication::postEvent(&receiver, new QEvent(QEvent::User));
    QTRY_VERIFY_WITH_TIMEOUT(release.releases() > before, 5000);
    release.setDelay(delay);
  }
};

int main(int argc, char** argv) { return demea::studio::run_studio_tests<StudioTest>(argc, argv); }

#include "studio_test.moc"
