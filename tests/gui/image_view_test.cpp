// Studio's image-to-mesh view (issue 14) on a real tiny depth-to-mesh bundle that the
// gui_tiny_image_bundle fixture trains with the demea CLI (ResNet-18 of width 16, 32 pixels, 3 epochs) from
// the gui_tiny_bundle hand model, and its image set (DEMEA_TEST_IMAGE_BUNDLE, DEMEA_TEST_IMAGES).
// Every number is compared with the engine's own demea::ImageModel; errors must be dialogs, which
// a timer answers here.
#include <QAction>
#include <QApplication>
#include <QDir>
#include <QFile>
#include <QMessageBox>
#include <QSignalSpy>
#include <QSlider>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTimer>
#include <QtTest>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/core/latent_ops.hpp"
#include "demea/reconstruct/image_to_mesh.hpp"
#include "demea/reconstruct/tracking.hpp"
#include "demea/render/image.hpp"
#include "editing/edit_controller.hpp"
#include "workers/export_job.hpp"
#include "panels/heatmap_panel.hpp"
#include "panels/latent_panel.hpp"
#include "main_window.hpp"
#include "message_box_answerer.hpp"
#include "views/mesh_view.hpp"
#include "model_session.hpp"
#include "panels/image_panel.hpp"
#include "point_cache.hpp"
#include "studio_cli.hpp"
#include "studio_test_main.hpp"
#include "tiny_bundle.hpp"
#include "workers/image_frames.hpp"

using namespace demea;
using namespace demea::studio;

namespace {

double max_difference(const Vertices& a, const Vertices& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() ? (a - b).cwiseAbs().maxCoeff() : 1e300;
}

// The view keeps positions as floats: equal up to float rounding of the mesh's extent.
bool same_mesh(const Vertices& shown, const Vertices& expected) {
  return max_difference(shown, expected) <= 1e-6 * std::max(1.0, expected.cwiseAbs().maxCoeff());
}

double max_difference(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return 1e300;
  double most = 0;
  for (size_t i = 0; i < a.size(); ++i) most = std::max(most, static_cast<double>(std::abs(a[i] - b[i])));
  return most;
}

double max_difference(const std::vector<Latent>& a, const std::vector<Latent>& b) {
  if (a.size() != b.size()) return 1e300;
  double most = 0;
  for (size_t i = 0; i < a.size(); ++i) most = std::max(most, max_difference(a[i], b[i]));
  return most;
}

}  // namespace

class ImageViewTest : public QObject {
  Q_OBJECT
 private:
  QString plain_bundle_, image_bundle_, images_;
  QTemporaryDir dir_;
  std::unique_ptr<MainWindow> window_;
  std::unique_ptr<ImageModel> engine_;  // the engine's own reconstruction, to compare with
  QTimer answerer_;
  QStringList dialogs_;

  // Waits for the encoding and for the pose it shows: the latent of `frame`, drawn.
  bool waitForFrame(int frame) {
    if (!QTest::qWaitFor([this] { return !window_->encodingImages(); }, 60000)) return false;
    if (!window_->imageFrames() || static_cast<size_t>(frame) >= window_->imageLatents().size()) return false;
    const Latent z = window_->imageLatents()[static_cast<size_t>(frame)];
    EditController* edit = window_->editController();
    return QTest::qWaitFor([&] { return !edit->busy() && edit->shownPose().latent == z && !edit->solveWorker()->busy(); }, 20000);
  }
  QString testImage(int sample) const { return QDir(images_).filePath(QString("test/%1_00.png").arg(sample, 6, 10, QChar('0'))); }
  QAction* action(const char* name) const { return window_->findChild<QAction*>(name); }

 private slots:
  void initTestCase() {
    const TinyBundle tiny = tiny_bundle_from_environment();
    image_bundle_ = qEnvironmentVariable("DEMEA_TEST_IMAGE_BUNDLE");
    images_ = qEnvironmentVariable("DEMEA_TEST_IMAGES");
    if (!tiny.present() || !QFile::exists(image_bundle_))
      QSKIP("no tiny image bundle: the gui_tiny_image_bundle fixture (demea data render + train-image) did not produce "
            "DEMEA_TEST_IMAGE_BUNDLE/DEMEA_TEST_IMAGES");
    plain_bundle_ = tiny.bundle;
    QVERIFY(dir_.isValid());
    engine_ = ImageModel::load(image_bundle_.toStdString());
    window_ = std::make_unique<MainWindow>();  // not headless: errors are dialogs, as a user sees them
    window_->resize(1400, 900);
    window_->show();
    QVERIFY(QTest::qWaitForWindowExposed(window_.get()));
    answer_message_boxes(answerer_, dialogs_);
  }

  void theCommandLineOffersImageOptions() {
    QStringList names;
    for (const HelpOption& option : studio_help_page().options) names << QString::fromStdString(option.name);
    QVERIFY(names.contains("--image"));
    QVERIFY(names.contains("--image-sequence"));
  }

  // The input panel's picture: RGB as it is; depth near bright, far dark, no depth (0) grey.
  void framePreviewsShowRgbAsItIsAndDepthFalseColoured() {
    const QString rgb = dir_.filePath("preview-rgb.png");
    std::vector<uint8_t> pixels(2 * 1 * 3);
    pixels = {200, 30, 10, 0, 120, 250};
    render::write_rgb_png(rgb.toStdString(), render::RgbImage{2, 1, pixels});
    const QImage colour = frame_preview(rgb.toStdString(), render::Modality::Rgb);
    QCOMPARE(colour.size(), QSize(2, 1));
    QCOMPARE(colour.pixelColor(0, 0), QColor(200, 30, 10));
    QCOMPARE(colour.pixelColor(1, 0), QColor(0, 120, 250));
    const QString depth = dir_.filePath("preview-depth.png");
    render::write_depth_png(depth.toStdString(), render::DepthImage{3, 1, {0.5f, 0.0f, 2.0f}});
    const QImage map = frame_preview(depth.toStdString(), render::Modality::Depth);
    QCOMPARE(map.size(), QSize(3, 1));
    QCOMPARE(map.pixelColor(1, 0), QColor(64, 64, 64));
    QVERIFY(map.pixelColor(0, 0).lightness() > map.pixelColor(2, 0).lightness());
    QVERIFY_THROWS_EXCEPTION(demea::Error, frame_preview(rgb.toStdString(), render::Modality::Depth));
  }

  // A plain autoencoder: the actions are disabled and say why; calling them anyway is a dialog.
  void withoutAnImageModelTheActionsAreDisabled() {
    QVERIFY(window_->openBundle(plain_bundle_));
    QVERIFY(!window_->session()->imageModel());
    for (const char* name : {"openImage", "openImageSequence"}) {
      QVERIFY(action(name));
      QVERIFY(!action(name)->isEnabled());
      QVERIFY2(action(name)->toolTip().contains("image-to-mesh"), qPrintable(action(name)->toolTip()));
    }
    const qsizetype shown = dialogs_.size();
    QVERIFY(!window_->openImage(testImage(0)));
    QTRY_COMPARE(dialogs_.size(), shown + 1);
    QVERIFY2(dialogs_.last().contains(testImage(0)) && dialogs_.last().contains("no image encoder"), qPrintable(dialogs_.last()));
  }

  // One depth image from the image set: the view shows ImageModel::decode(encode_image(png)), the
  // sliders its latent, the input panel the 32 x 32 depth map, the heatmap the test sample it shows.
  void anImageFromAnImageSetShowsItsReconstructionAndHeatmap() {
    QVERIFY(window_->openBundle(image_bundle_));
    QVERIFY(window_->session()->imageModel());
    QVERIFY(action("openImage")->isEnabled() && action("openImageSequence")->isEnabled());
    const QString png = testImage(1);
    QVERIFY(window_->openImage(png));
    QVERIFY(waitForFrame(0));
    const Latent z = engine_->encode_image(png.toStdString());
    QVERIFY(max_difference(window_->latentPanel()->latent(), z) < 1e-6);
    const Vertices expected = engine_->decode(z);
    QVERIFY2(same_mesh(window_->view()->positions(), expected),
             qPrintable(QString::number(max_difference(window_->view()->positions(), expected))));
    ImagePanel* panel = window_->imagePanel();
    QCOMPARE(panel->image().size(), QSize(32, 32));
    QCOMPARE(panel->frameCount(), 1);
    QVERIFY2(panel->caption().contains("test sample 1"), qPrintable(panel->caption()));
    HeatmapPanel* heatmap = window_->heatmapPanel();
    QVERIFY(heatmap->hasReference());
    const Dataset data = Dataset::open(window_->imageFrames()->dataset->dir());
    QVERIFY(max_difference(heatmap->reference()->V, data.test().sample_vertices(1)) == 0);
    const Eigen::VectorXd errors = (expected - data.test().sample_vertices(1)).rowwise().norm();
    QCOMPARE(heatmap->errors().size(), errors.size());
    QVERIFY2(std::abs(heatmap->errors().mean() - errors.mean()) < 1e-5 * std::max(1.0, errors.mean()),
             qPrintable(QString("%1 against %2").arg(heatmap->errors().mean()).arg(errors.mean())));
    QVERIFY(errors.mean() > 0);
  }

  // The same image outside its image set: the reconstruction, no heatmap, and the panel says why.
  void anImageOutsideAnImageSetHasNoGroundTruth() {
    const QString copy = dir_.filePath("loose.png");
    QVERIFY(QFile::copy(testImage(2), copy));
    QVERIFY(window_->openImage(copy));
    QVERIFY(waitForFrame(0));
    QVERIFY(same_mesh(window_->view()->positions(), engine_->decode(engine_->encode_image(copy.toStdString()))));
    QVERIFY(!window_->heatmapPanel()->hasReference());
    QVERIFY2(window_->imagePanel()->caption().contains("unknown"), qPrintable(window_->imagePanel()->caption()));
  }

  // An RGB image for a depth model, a file that is no PNG, a folder without frames: a dialog
  // naming the file each time, and the previous reconstruction stays.
  void wrongInputIsADialogNamingTheFile() {
    const Vertices before = window_->view()->positions();
    const QString rgb = dir_.filePath("colour.png");
    render::write_rgb_png(rgb.toStdString(), render::RgbImage{8, 8, std::vector<uint8_t>(8 * 8 * 3, 90)});
    const QString text = dir_.filePath("notes.png");
    QFile file(text);
    QVERIFY(file.open(QIODevice::WriteOnly));
    file.write("not a picture\n");
    file.close();
    const QString empty = dir_.filePath("empty");
    QVERIFY(QDir().mkpath(empty));
    for (const QString& bad : {rgb, text}) {
      const qsizetype shown = dialogs_.size();
      QVERIFY(!window_->openImage(bad));
      QTRY_COMPARE(dialogs_.size(), shown + 1);
      QVERIFY2(dialogs_.last().contains(bad) && dialogs_.last().contains("depth images"), qPrintable(dialogs_.last()));
    }
    const qsizetype shown = dialogs_.size();
    QVERIFY(!window_->openImageSequence(empty));
    QTRY_COMPARE(dialogs_.size(), shown + 1);
    QVERIFY2(dialogs_.last().contains(empty), qPrintable(dialogs_.last()));
    QCOMPARE(window_->view()->positions(), before);
  }

  // The test images as a sequence: alpha 1 is every frame's own reconstruction, alpha 0.5 the
  // engine's smoothing of the engine's latents; moving alpha re-decodes the frame shown.
  // A body-crop model learnt S.6's normalised meshes: its ground truth must be normalised the
  // same way, and a dataset without the spine regions (this hand set) gives no truth and says why.
  void aBodyCropModelsTruthNeedsTheSpineRegions() {
    ImageFrames frames;
    frames.paths = image_sequence_frames(QDir(images_).filePath("test").toStdString());
    const int64_t vertices = engine_->mesh_template().mesh.num_vertices();
    find_ground_truth(frames, vertices, render::DepthNormalisation::Range);
    QVERIFY(frames.hasTruth(0));
    QVERIFY(!frames.spine);
    find_ground_truth(frames, vertices, render::DepthNormalisation::BodyCrop);
    QVERIFY(!frames.hasTruth(0));
    QVERIFY2(frames.truth_note.contains("spine_top"), qPrintable(frames.truth_note));
  }

  void aSequenceSmoothsWithAlpha() {
    const QString folder = QDir(images_).filePath("test");
    QVERIFY(window_->openImageSequence(folder));
    QVERIFY(waitForFrame(0));
    const std::vector<std::string> frames = image_sequence_frames(folder.toStdString());
    QCOMPARE(window_->imageFrames()->paths, frames);
    ImagePanel* panel = window_->imagePanel();
    QCOMPARE(panel->frameCount(), static_cast<int>(frames.size()));
    QCOMPARE(panel->alpha(), 1.0);
    std::vector<Latent> single;
    for (const auto& frame : frames) single.push_back(engine_->encode_image(frame));
    QVERIFY2(max_difference(window_->imageLatents(), single) < 1e-4,
             qPrintable(QString::number(max_difference(window_->imageLatents(), single))));
    panel->setFrame(3);
    QVERIFY(waitForFrame(3));
    QVERIFY(same_mesh(window_->view()->positions(), engine_->decode(window_->imageLatents()[3])));
    QVERIFY(max_difference(window_->view()->positions(), engine_->decode(single[3])) < 1e-3);
    QVERIFY(window_->heatmapPanel()->hasReference());
    QVERIFY2(panel->caption().contains("frame 4 of 6"), qPrintable(panel->caption()));

    const std::vector<Latent> smoothed = smooth_latents(encode_frames(*engine_, frames), 0.5);
    panel->setAlpha(0.5);
    QCOMPARE(panel->alpha(), 0.5);
    QVERIFY(max_difference(window_->imageLatents(), smoothed) < 1e-6);
    // The smoothing changed something: frame 1 moved half its step from frame 0 (z'_1 - z_1 =
    // (z_0 - z_1) / 2). A tiny encoder trained for seconds codes its frames close together (an ASan
    // build's fixture: steps under 1e-4), so the bound is relative to the step.
    const double first_step = max_difference(single[1], single[0]);
    QVERIFY2(first_step > 0, "the fixture's encoder gives its first two frames one code");
    QVERIFY2(max_difference(smoothed[1], single[1]) > 0.49 * first_step, qPrintable(QString::number(first_step)));
    QVERIFY(waitForFrame(3));
    QCOMPARE(panel->frame(), 3);
    QVERIFY(same_mesh(window_->view()->positions(), engine_->decode(smoothed[3])));
    QVERIFY(max_difference(window_->latentPanel()->latent(), smoothed[3]) < 1e-6);
    panel->setPlaying(true);
    QTRY_VERIFY_WITH_TIMEOUT(panel->frame() != 3, 5000);
    panel->setPlaying(false);
  }

  // The smoothed sequence through the sequence export: an MDD cache with one frame per image.
  void theSmoothedSequenceExports() {
    QVERIFY(window_->imageLatents().size() > 1);
    ExportJob* job = window_->exportImageSequenceAs(dir_.filePath("track.mdd"), ExportChoices{}, false);
    QVERIFY(job);
    QSignalSpy finished(job, &ExportJob::finished);
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 30000);
    const PointCache cache = read_mdd(dir_.filePath("track.mdd").toStdString());
    QCOMPARE(cache.frames.size(), window_->imageLatents().size());
  }

  // Encoding 96 frames is cancelled: nothing changes, the status bar says so.
  void encodingCanBeCancelled() {
    const QString many = dir_.filePath("many");
    QVERIFY(QDir().mkpath(many));
    for (int i = 0; i < 96; ++i) QVERIFY(QFile::copy(testImage(i % 6), QDir(many).filePath(QString("f%1.png").arg(i, 3, 10, QChar('0')))));
    const ImageFrames* before = window_->imageFrames();
    QVERIFY(window_->openImageSequence(many));
    QVERIFY(window_->encodingImages());
    window_->cancelImageEncoding();
    QTRY_VERIFY_WITH_TIMEOUT(!window_->encodingImages(), 60000);
    QCOMPARE(window_->imageFrames(), before);
    QVERIFY2(window_->statusBar()->currentMessage().contains("cancelled"), qPrintable(window_->statusBar()->currentMessage()));
  }

  void cleanupTestCase() { window_.reset(); }
};

int main(int argc, char** argv) { return demea::studio::run_studio_tests<ImageViewTest>(argc, argv); }

#include "image_view_test.moc"
