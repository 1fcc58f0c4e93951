// The Latent map dock on the tiny bundle of the gui_tiny_bundle fixture (DEMEA_TEST_BUNDLE,
// DEMEA_TEST_DATA): encoding the dataset, hover, click, drag, the marker, paths exported through
// the sequence export, neighbours; and the hover frame time over 50,000 synthetic points.
#include <QApplication>
#include <QDir>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QFile>
#include <QSignalSpy>
#include <QSlider>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTreeWidget>
#include <QUndoStack>
#include <QWheelEvent>
#include <QtTest>
#include <algorithm>
#include <iostream>
#include <random>

#include "workers/decode_worker.hpp"
#include "demea/data/dataset.hpp"
#include "demea/io/export.hpp"
#include "point_cache.hpp"
#include "editing/edit_controller.hpp"
#include "workers/export_job.hpp"
#include "panels/latent_panel.hpp"
#include "main_window.hpp"
#include "views/mesh_view.hpp"
#include "model_session.hpp"
#include "panels/latent_map_panel.hpp"
#include "studio_test_main.hpp"
#include "tiny_bundle.hpp"
#include "views/latent_map_view.hpp"

using namespace demea;
using namespace demea::studio;

namespace {

void send_mouse(QWidget* widget, QEvent::Type type, const QPointF& pixel, Qt::MouseButton button = Qt::NoButton,
                Qt::KeyboardModifiers modifiers = Qt::NoModifier) {
  const Qt::MouseButtons held = type == QEvent::MouseButtonRelease ? Qt::NoButton : Qt::MouseButtons(button);
  QMouseEvent event(type, pixel, widget->mapToGlobal(pixel), type == QEvent::MouseMove ? Qt::NoButton : button, held,
                    modifiers);
  QApplication::sendEvent(widget, &event);
}

void click(QWidget* widget, const QPointF& pixel) {
  send_mouse(widget, QEvent::MouseButtonPress, pixel, Qt::LeftButton);
  send_mouse(widget, QEvent::MouseButtonRelease, pixel, Qt::LeftButton);
}

// A pixel of the plot with no sample within the pick radius, searched from `start` outwards.
QPointF empty_pixel(const LatentMapView* view, const QPointF& start) {
  for (int r = 0; r < 400; r += 3)
    for (int dx : {-r, r})
      for (int dy : {-r, 0, r}) {
        const QPointF p = start + QPointF(dx, dy);
        if (p.x() < 60 || p.y() < 15 || p.x() > view->width() - 15 || p.y() > view->height() - 45) continue;
        if (view->map()->nearest_point(view->toMap(p), 2 * LatentMapView::kPickRadiusPixels / (view->toScreen({1, 0}).x() - view->toScreen({0, 0}).x())) < 0)
          return p;
      }
  return {-1, -1};
}

double percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  return values[static_cast<size_t>(p * static_cast<double>(values.size() - 1) + 0.5)];
}

}  // namespace

class LatentMapTest : public QObject {
  Q_OBJECT
 private:
  QString bundle_, data_;
  QTemporaryDir dir_;
  std::unique_ptr<MainWindow> window_;
  std::shared_ptr<ModelSession> session_;
  LatentMapPanel* panel_ = nullptr;

  bool idle() const { return !window_->decodeWorker()->busy() && !window_->editController()->busy(); }

 private slots:
  void initTestCase() {
    const TinyBundle tiny = tiny_bundle_from_environment();
    if (!tiny.present())
      QSKIP("no tiny bundle: the gui_tiny_bundle fixture did not produce DEMEA_TEST_BUNDLE/DEMEA_TEST_DATA");
    bundle_ = tiny.bundle;
    data_ = tiny.data;
    window_ = headless_main_window();
    QVERIFY(QTest::qWaitForWindowExposed(window_.get()));
    QVERIFY(window_->openBundle(bundle_));
    session_ = ModelSession::open(bundle_.toStdString());
    panel_ = window_->latentMapPanel();
    QVERIFY(panel_ != nullptr);
    window_->dock("latentMapDock")->show();
    window_->dock("latentMapDock")->raise();
  }

  void computingWithoutADatasetSaysWhatIsMissing() {
    QSignalSpy failed(panel_, &LatentMapPanel::failed);
    QVERIFY(!panel_->computeMap());
    QCOMPARE(failed.count(), 1);
    QVERIFY(failed.first().at(1).toString().contains("dataset"));
    QVERIFY(window_->exportLatentPathAs(dir_.filePath("none.pc2"), ExportChoices{}, false) == nullptr);
    QVERIFY(window_->lastError().contains("draw a path"));
  }

  void computeMapEncodesEverySampleOfBothSplits() {
    QVERIFY(window_->openDataset(data_));
    QSignalSpy ready(panel_, &LatentMapPanel::mapReady);
    QVERIFY(panel_->computeMap());
    QVERIFY(panel_->busy());
    QTRY_VERIFY_WITH_TIMEOUT(ready.count() == 1 && !panel_->busy(), 120000);
    const Dataset& dataset = *window_->dataset();
    const LatentMap& map = *panel_->data().map;
    QCOMPARE(static_cast<long long>(map.size()), static_cast<long long>(dataset.train().samples() + dataset.test().samples()));
    // Sample 3 is training sample 3, the last one the last test sample; their latents are the model's.
    QVERIFY(!panel_->data().samples[3].test && panel_->data().samples[3].index == 3);
    QVERIFY(panel_->data().samples.back().test);
    const Latent z = session_->encode(dataset.train().sample_vertices(3));
    for (size_t k = 0; k < z.size(); ++k) QVERIFY(std::abs(map.latent(3)[k] - z[k]) < 1e-4f);
    QVERIFY(panel_->data().samples[3].error > 0);
    const Eigen::Vector2d explained = map.explained_variance();
    QVERIFY(explained(0) >= explained(1) && explained(0) > 0 && explained.sum() <= 1 + 1e-9);
  }

  void hoverShowsTheSamplesLabelAndThumbnail() {
    LatentMapView* view = panel_->view();
    const int sample = 7;
    const QPointF pixel = view->toScreen(panel_->data().map->point(sample));
    send_mouse(view, QEvent::MouseMove, pixel);
    QCOMPARE(view->hoveredIndex(), sample);
    const SampleLabel& label = window_->dataset()->meta().train_labels[7];
    QVERIFY(panel_->hoverText().startsWith("train 7: "));
    QVERIFY(panel_->hoverText().contains(QString::fromStdString(label.identity)));
    QVERIFY(panel_->hoverText().contains(QString::fromStdString(label.sequence)));
    QTRY_VERIFY_WITH_TIMEOUT(!view->hoverThumbnail().isNull(), 5000);
    const QImage thumbnail = view->hoverThumbnail();
    int drawn = 0;
    for (int y = 0; y < thumbnail.height(); ++y)
      for (int x = 0; x < thumbnail.width(); ++x) drawn += qAlpha(thumbnail.pixel(x, y)) > 0;
    QVERIFY(drawn > thumbnail.width() * thumbnail.height() / 20);  // the hand covers part of it
  }

  void clickDecodesThatSample() {
    LatentMapView* view = panel_->view();
    const int sample = panel_->data().map->size() - 1;  // a test sample
    click(view, view->toScreen(panel_->data().map->point(sample)));
    QVERIFY(window_->latentPanel()->latent() == panel_->data().map->latent(sample));
    QTRY_VERIFY_WITH_TIMEOUT(idle(), 10000);
    const Vertices expected = session_->decode(panel_->data().map->latent(sample));
    QVERIFY((window_->view()->positions() - expected).cwiseAbs().maxCoeff() < 1e-4);
    QVERIFY(panel_->currentPoint().has_value());
    QVERIFY((*panel_->currentPoint() - panel_->data().map->point(sample)).norm() < 1e-5);
    // The sample itself is its own nearest neighbour, at distance 0, listed first.
    QCOMPARE(panel_->neighbours().front().index, sample);
    QCOMPARE(panel_->neighbours().front().distance, 0.0);
    QCOMPARE(panel_->neighbourList()->topLevelItemCount(), LatentMapPanel::kNeighbours);
    QVERIFY(panel_->neighbourList()->topLevelItem(0)->text(0).startsWith("test "));
  }

  void dragOverEmptySpaceDecodesUnderTheCursorAsOneEdit() {
    LatentMapView* view = panel_->view();
    const LatentMap& map = *panel_->data().map;
    const QPointF start = empty_pixel(view, view->rect().center()), end = empty_pixel(view, view->rect().center() + QPointF(60, 40));
    QVERIFY(start.x() >= 0 && end.x() >= 0);
    QUndoStack* undo = window_->editController()->undoStack();
    const int steps = undo->count();
    send_mouse(view, QEvent::MouseButtonPress, start, Qt::LeftButton);
    QVERIFY(window_->latentPanel()->latent() == map.unproject(view->toMap(start)));
    for (int i = 1; i <= 5; ++i) {
      const QPointF pixel = start + (end - start) * (i / 5.0);
      send_mouse(view, QEvent::MouseMove, pixel, Qt::LeftButton);
      QVERIFY(window_->latentPanel()->latent() == map.unproject(view->toMap(pixel)));
      // The marker sits under the cursor: the map and the sliders agree.
      QVERIFY((*panel_->currentPoint() - view->toMap(pixel)).norm() < 1e-4 * map.bounds().sizes().maxCoeff());
    }
    send_mouse(view, QEvent::MouseButtonRelease, end, Qt::LeftButton);
    QCOMPARE(undo->count(), steps + 1);
    QTRY_VERIFY_WITH_TIMEOUT(idle(), 10000);
    const Vertices expected = session_->decode(map.unproject(view->toMap(end)));
    QVERIFY((window_->view()->positions() - expected).cwiseAbs().maxCoeff() < 1e-4);
  }

  // Undo sets the pose without touching the sliders' signal, as a solve does: the marker follows
  // the pose the view shows (EditController::meshShown).
  void markerFollowsPosesTheEditorShows() {
    const Latent dragged = window_->latentPanel()->latent();
    QUndoStack* undo = window_->editController()->undoStack();
    undo->undo();
    QTRY_VERIFY_WITH_TIMEOUT(idle() && window_->editController()->shownPose().latent != dragged, 10000);
    const Latent shown = window_->editController()->shownPose().latent;
    QVERIFY((*panel_->currentPoint() - panel_->data().map->project(shown)).norm() < 1e-9);
    undo->redo();
    QTRY_VERIFY_WITH_TIMEOUT(idle() && window_->editController()->shownPose().latent == dragged, 10000);
    QVERIFY((*panel_->currentPoint() - panel_->data().map->project(dragged)).norm() < 1e-9);
  }

  // A drag of an ED node solves for the latent; every pose the solve shows moves the marker.
  void markerFollowsAnEditSolve() {
    EditController* edit = window_->editController();
    MeshView* view = window_->view();
    const LatentMap& map = *panel_->data().map;
    const Latent before = edit->shownPose().latent;
    int shown = 0, off_marker = 0;
    const auto connection = connect(edit, &EditController::meshShown, this, [&] {
      ++shown;
      if (!panel_->currentPoint() || (*panel_->currentPoint() - map.project(edit->shownPose().latent)).norm() > 1e-9)
        ++off_marker;
    });
    const Vertices& V = view->positions();
    const double diagonal = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
    emit view->nodePressed(0, false);
    emit view->selectionDragStarted(0);
    for (int step = 1; step <= 3; ++step) emit view->selectionDragMoved(Eigen::Vector3d(0.03 * step * diagonal, 0, 0));
    emit view->selectionDragFinished();
    QTRY_VERIFY_WITH_TIMEOUT(!edit->busy() && idle(), 30000);
    disconnect(connection);
    QVERIFY(shown > 0);
    QCOMPARE(off_marker, 0);
    QVERIFY(edit->shownPose().latent != before);
    QVERIFY((*panel_->currentPoint() - map.project(edit->shownPose().latent)).norm() < 1e-9);
  }

  void markerFollowsASliderMove() {
    QSlider* slider = window_->latentPanel()->slider(0);
    slider->setValue(slider->maximum());
    const Latent z = window_->latentPanel()->latent();
    QVERIFY((*panel_->currentPoint() - panel_->data().map->project(z)).norm() < 1e-9);
    QTRY_VERIFY_WITH_TIMEOUT(idle(), 10000);
    QVERIFY((*panel_->currentPoint() - panel_->data().map->project(z)).norm() < 1e-9);
  }

  void drawnPathExportsOneFramePerPathFrame() {
    LatentMapView* view = panel_->view();
    const QRect plot = view->rect().adjusted(70, 20, -30, -60);
    send_mouse(view, QEvent::MouseButtonPress, plot.topLeft(), Qt::LeftButton, Qt::ShiftModifier);
    for (const QPoint& p : {plot.center(), plot.bottomRight()}) send_mouse(view, QEvent::MouseMove, p, Qt::LeftButton, Qt::ShiftModifier);
    send_mouse(view, QEvent::MouseButtonRelease, plot.bottomRight(), Qt::LeftButton, Qt::ShiftModifier);
    QCOMPARE(view->path().size(), size_t(3));
    panel_->setPathFrames(12);
    const std::vector<Latent> latents = panel_->pathLatents();
    QCOMPARE(latents.size(), size_t(12));
    QVERIFY(latents.front() == panel_->data().map->unproject(view->path().front()));
    ExportChoices choices;
    choices.up = UpAxis::Z;
    choices.units = "cm";
    ExportJob* job = window_->exportLatentPathAs(dir_.filePath("path.pc2"), choices, false);
    QVERIFY(job != nullptr);
    QSignalSpy finished(job, &ExportJob::finished);
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 30000);
    const PointCache cache = read_pc2(dir_.filePath("path.pc2").toStdString());
    QCOMPARE(cache.frames.size(), size_t(12));
    const double scale = parse_export_scale("--scale", "cm", session_->info().units);
    const Vertices first = to_file_frame(session_->decode(latents.front()), UpDirection{}, UpAxis::Z, scale);
    QVERIFY((cache.frames.front() - first).cwiseAbs().maxCoeff() < 1e-4 * scale);
  }

  void coloringByErrorShowsAGradientLegend() {
    panel_->setColoring(LatentMapPanel::Coloring::Error);
    QImage image(panel_->view()->size(), QImage::Format_ARGB32);
    panel_->view()->render(&image);
    panel_->setColoring(LatentMapPanel::Coloring::Split);
    QImage split(panel_->view()->size(), QImage::Format_ARGB32);
    panel_->view()->render(&split);
    QVERIFY(image != split);
    panel_->setColoring(LatentMapPanel::Coloring::Identity);
  }

  // A dataset of another mesh: a clear message naming both vertex counts, and the map stays.
  void aDatasetOfAnotherMeshIsRefused() {
    const QString other = dir_.filePath("triangle-dataset");
    QVERIFY(QDir().mkpath(other));
    TriMesh triangle{Vertices(3, 3), Faces(1, 3)};
    triangle.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
    triangle.F << 0, 1, 2;
    DatasetMeta meta;
    meta.units = session_->info().units;
    for (const char* split : {"train", "test"}) {
      NpyWriter writer(QDir(other).filePath(QString(split) + ".npy").toStdString(), 3);
      writer.append(triangle.V);
      writer.close();
      (std::string(split) == "train" ? meta.train_labels : meta.test_labels).push_back({"a", "b", 0});
    }
    write_dataset_files(other.toStdString(), triangle, meta);
    QVERIFY(window_->openDataset(other));
    const int samples = panel_->data().map->size();
    QSignalSpy failed(panel_, &LatentMapPanel::failed);
    QVERIFY(panel_->computeMap());
    QTRY_VERIFY_WITH_TIMEOUT(failed.count() == 1 && !panel_->busy(), 20000);
    const QString message = failed.first().at(1).toString();
    QVERIFY2(message.contains("3 vertices") && message.contains(QString::number(session_->meshTemplate().mesh.num_vertices())),
             qPrintable(message));
    QCOMPARE(panel_->data().map->size(), samples);
    QVERIFY(window_->openDataset(data_));
  }

  void hoverAndZoomOver50000PointsPickSamplesAndPrintFrameTimes() {
    constexpr int kPoints = 50000, kMoves = 400, kDimensions = 32;
    std::mt19937 rng(4);
    std::normal_distribution<float> normal;
    std::vector<Latent> latents(kPoints, Latent(kDimensions));
    std::vector<LatentMapSample> samples(kPoints);
    std::vector<SampleLabel> labels(kPoints);
    for (int i = 0; i < kPoints; ++i) {
      for (int d = 0; d < kDimensions; ++d) latents[static_cast<size_t>(i)][static_cast<size_t>(d)] = normal(rng) * (1.0f + (i % 10 == d ? 3.0f : 0.0f));
      samples[static_cast<size_t>(i)] = {i % 5 == 0, i, 0, 0, 0, std::abs(normal(rng))};
      labels[static_cast<size_t>(i)] = {"identity " + std::to_string(i % 10), "clip " + std::to_string(i % 7), i};
    }
    QElapsedTimer fit;
    fit.start();
    LatentMapPanel panel;
    panel.setData(make_latent_map_data(latents, samples, labels, "mm"));
    const double fit_ms = static_cast<double>(fit.nsecsElapsed()) / 1e6;
    panel.resize(640, 760);
    panel.show();
    QVERIFY(QTest::qWaitForWindowExposed(&panel));
    LatentMapView* view = panel.view();
    std::uniform_real_distribution<double> x(60, view->width() - 15), y(15, view->height() - 45);
    std::vector<double> frames, paints;
    int hovered = 0;
    for (int i = 0; i < kMoves; ++i) {
      const QPointF pixel(x(rng), y(rng));
      QElapsedTimer clock;
      clock.start();
      send_mouse(view, QEvent::MouseMove, pixel);
      panel.setCurrentLatent(latents[static_cast<size_t>(i)]);  // the marker and neighbours move too
      view->repaint();
      frames.push_back(static_cast<double>(clock.nsecsElapsed()) / 1e6);
      paints.push_back(view->lastPaintMilliseconds());
      hovered += view->hoveredIndex() >= 0;
    }
    // Zooming redraws every dot: the wheel's frame time.
    std::vector<double> zooms;
    for (int i = 0; i < 20; ++i) {
      const QPointF centre = view->rect().center();
      QWheelEvent wheel(centre, view->mapToGlobal(centre), QPoint(), QPoint(0, i % 2 ? -120 : 120), Qt::NoButton,
                        Qt::NoModifier, Qt::NoScrollPhase, false);
      QElapsedTimer clock;
      clock.start();
      QApplication::sendEvent(view, &wheel);
      view->repaint();
      zooms.push_back(static_cast<double>(clock.nsecsElapsed()) / 1e6);
    }
    std::cout << "latent map, 50000 points: zoom frame (every dot redrawn) over 20 wheel steps: median "
              << percentile(zooms, 0.5) << " ms, max " << percentile(zooms, 1.0) << " ms\n";
    std::cout << "latent map, " << kPoints << " points of " << kDimensions << " dimensions (fit " << fit_ms
              << " ms), view " << view->width() << " x " << view->height() << ": hover frame (pick, marker, "
              << "8 neighbours, repaint) over " << kMoves << " moves, " << hovered << " on a sample: median "
              << percentile(frames, 0.5) << " ms, p95 " << percentile(frames, 0.95) << " ms, max "
              << percentile(frames, 1.0) << " ms; paintEvent alone median " << percentile(paints, 0.5) << " ms\n";
    // The frame times are printed, not asserted: machines are noisy, and under ASan the p95 hover
    // frame was over 33 ms while every function of the suite worked.
    QVERIFY(hovered > 0);
  }

  void cleanupTestCase() { window_.reset(); }
};

int main(int argc, char** argv) { return demea::studio::run_studio_tests<LatentMapTest>(argc, argv); }

#include "latent_map_test.moc"
