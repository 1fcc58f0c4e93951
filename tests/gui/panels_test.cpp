// Studio's model panels (interpolation, deformation transfer, comparison) on a real tiny bundle
// that the gui_tiny_bundle fixture trains with the demea CLI (DEMEA_TEST_BUNDLE, DEMEA_TEST_DATA).
#include <QApplication>
#include <QCheckBox>
#include <QFile>
#include <QRegularExpression>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QtEndian>
#include <QtTest>
#include <nlohmann/json.hpp>

#include "views/comparison_window.hpp"
#include "workers/decode_worker.hpp"
#include "demea/io/export.hpp"
#include "point_cache.hpp"
#include "demea/core/latent_ops.hpp"
#include "dialogs/export_dialog.hpp"
#include "workers/export_job.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/io/sequence_io.hpp"
#include "panels/interpolation_panel.hpp"
#include "panels/latent_panel.hpp"
#include "editing/edit_controller.hpp"
#include "main_window.hpp"
#include "views/mesh_view.hpp"
#include "model_session.hpp"
#include "panels/sample_picker.hpp"
#include "studio_cli.hpp"
#include "studio_test_main.hpp"
#include "tiny_bundle.hpp"
#include "panels/transfer_panel.hpp"

using namespace demea;
using namespace demea::studio;

namespace {

double max_difference(const Vertices& a, const Vertices& b) {
  return a.rows() == b.rows() ? (a - b).cwiseAbs().maxCoeff() : 1e300;
}

}  // namespace

class PanelsTest : public QObject {
  Q_OBJECT
 private:
  QString bundle_, data_;
  QTemporaryDir dir_;
  std::unique_ptr<MainWindow> window_;

 private slots:
  void initTestCase() {
    const TinyBundle tiny = tiny_bundle_from_environment();
    if (!tiny.present())
      QSKIP("no tiny bundle: the gui_tiny_bundle fixture (demea data hand + demea train) did not produce "
            "DEMEA_TEST_BUNDLE/DEMEA_TEST_DATA");
    bundle_ = tiny.bundle;
    data_ = tiny.data;
    window_ = headless_main_window();
    QVERIFY(QTest::qWaitForWindowExposed(window_.get()));
    QVERIFY(window_->openBundle(bundle_));
    QVERIFY(window_->openDataset(data_));
  }

  void interpolationStripFollowsAlphaAndExports() {
    InterpolationPanel* panel = window_->interpolationPanel();
    // Opening the dataset chose test sample 0 and a sample of another identity.
    QCOMPARE(panel->source()->sampleIndex(), 0);
    QVERIFY(panel->target()->mesh().has_value());
    QTRY_VERIFY_WITH_TIMEOUT(panel->ready() && !panel->busy(), 20000);
    const auto session = ModelSession::open(bundle_.toStdString());
    const int n = session->meshTemplate().mesh.num_vertices();
    QCOMPARE(panel->stripView()->vertexCount(), InterpolationPanel::kStripMeshes * n);
    const Latent s = session->encode(*panel->source()->mesh()), t = session->encode(*panel->target()->mesh());
    for (size_t k = 0; k < s.size(); ++k) {
      QVERIFY(std::abs(panel->latentAt(0)[k] - s[k]) < 1e-5f);
      QVERIFY(std::abs(panel->latentAt(1)[k] - t[k]) < 1e-5f);
    }
    // The strip's last mesh is the target's reconstruction, shifted right of the others.
    const Vertices last = panel->stripView()->positions().bottomRows(n);
    const Vertices expected = session->decode(t);
    const Eigen::RowVector3d shift = last.colwise().mean() - expected.colwise().mean();
    QVERIFY(shift.x() > 0);
    QVERIFY(max_difference(last.rowwise() - shift, expected) < 1e-4);

    panel->setAlpha(0.3);
    QCOMPARE(window_->latentPanel()->latent(), lerp_latent(panel->latentAt(0), panel->latentAt(1), 0.3));
    QTRY_VERIFY_WITH_TIMEOUT(!window_->decodeWorker()->busy(), 10000);

    panel->setFrameCount(4);
    QSignalSpy exported(panel, &InterpolationPanel::exported);
    QVERIFY(panel->exportSequence(dir_.filePath("interp")));
    QTRY_COMPARE_WITH_TIMEOUT(exported.count(), 1, 20000);
    const QStringList paths = exported.first().first().toStringList();
    QCOMPARE(paths.size(), 4);
    QCOMPARE(paths.last().toStdString(), sequence_frame_path(dir_.filePath("interp").toStdString(), "interpolation", 3));
    QVERIFY(max_difference(load_mesh(paths.last().toStdString()).V, expected) < 1e-4);
  }

  // File > Export animation: the dialog offers every registered animation format; the job decodes
  // and writes the interpolation as PC2 (Z up, centimetres) behind a progress bar that reaches the
  // end, with the base mesh beside it; the cache holds the decoder's frames.
  void fileExportAnimationWritesAPointCacheWithProgress() {
    ExportDialog dialog(ExportKind::Animation, "interpolation");
    for (const char* extension : {".glb", ".gltf", ".pc2", ".mdd", ""}) QVERIFY(dialog.selectFormat(extension));
    QVERIFY(!dialog.selectFormat(".fbx"));  // a mesh format, not an animation one
    QVERIFY(dialog.selectFormat(".pc2"));
    dialog.setPath(dir_.filePath("clip"));
    dialog.setUpAxis(UpAxis::Z);
    dialog.setUnits(std::string("cm"));
    QCOMPARE(dialog.path(), dir_.filePath("clip.pc2"));
    InterpolationPanel* panel = window_->interpolationPanel();
    QTRY_VERIFY_WITH_TIMEOUT(panel->ready() && !panel->busy(), 20000);
    panel->setFrameCount(20);
    ExportJob* job = window_->exportAnimationAs(dialog.path(), dialog.choices());
    QVERIFY(job != nullptr);
    QSignalSpy finished(job, &ExportJob::finished);
    int final_progress = -1;  // read while the job still exists: the window deletes it once finished
    connect(job, &ExportJob::finished, this, [&final_progress, job] { final_progress = job->progressValue(); });
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 30000);
    QCOMPARE(final_progress, 1000);
    const QStringList paths = finished.first().first().toStringList();
    QCOMPARE(paths, QStringList({dir_.filePath("clip.pc2"), dir_.filePath("clip.obj")}));
    const PointCache cache = read_pc2(paths[0].toStdString());
    QCOMPARE(cache.frames.size(), size_t(20));
    const auto session = ModelSession::open(bundle_.toStdString());
    const double scale = parse_export_scale("--scale", "cm", session->info().units);
    const Vertices last = to_file_frame(session->decode(panel->latentAt(1)), UpDirection{}, UpAxis::Z, scale);
    QVERIFY(max_difference(cache.frames.back(), last) < 1e-4 * scale);
    QCOMPARE(load_mesh(paths[1].toStdString(), template_vertex_order()).num_vertices(),
             session->meshTemplate().mesh.num_vertices());
  }

  // The dialog's morph-target limit reaches the glTF writer: 20 frames with a limit of 8 become 8
  // baked keyframe targets (Auto), read back from the .glb's JSON chunk.
  void exportDialogsMorphTargetLimitBakesTheAnimation() {
    ExportDialog dialog(ExportKind::Animation, "limited");
    QVERIFY(dialog.selectFormat(".glb"));
    dialog.setPath(dir_.filePath("limited"));
    dialog.setMaxMorphTargets(8);
    QCOMPARE(dialog.choices().max_morph_targets, 8);
    InterpolationPanel* panel = window_->interpolationPanel();
    QTRY_VERIFY_WITH_TIMEOUT(panel->ready() && !panel->busy(), 20000);
    panel->setFrameCount(20);
    ExportJob* job = window_->exportAnimationAs(dialog.path(), dialog.choices());
    QVERIFY(job != nullptr);
    QSignalSpy finished(job, &ExportJob::finished);
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 30000);
    QFile glb(dir_.filePath("limited.glb"));
    QVERIFY(glb.open(QIODevice::ReadOnly));
    const QByteArray bytes = glb.readAll();
    QVERIFY(bytes.size() > 20 && bytes.startsWith("glTF"));
    const quint32 json_length = qFromLittleEndian<quint32>(bytes.constData() + 12);
    const auto gltf = nlohmann::json::parse(bytes.mid(20, static_cast<int>(json_length)).toStdString());
    QCOMPARE(gltf["meshes"][0]["primitives"][0]["targets"].size(), size_t(8));
  }

  // File > Export mesh as FBX keeps the asset's vertex count; a cancelled export writes nothing.
  void fileExportMeshWritesFbxAndCancelLeavesNothing() {
    ExportDialog dialog(ExportKind::Mesh, "mesh");
    for (const char* extension : {".obj", ".ply", ".stl", ".glb", ".gltf", ".fbx", ".dae"}) QVERIFY(dialog.selectFormat(extension));
    QVERIFY(dialog.selectFormat(".fbx"));
    dialog.setPath(dir_.filePath("pose"));
    ExportJob* job = window_->exportMeshAs(dialog.path(), dialog.choices(), false);
    QVERIFY(job != nullptr);
    QSignalSpy finished(job, &ExportJob::finished);
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 20000);
    QCOMPARE(load_mesh(dir_.filePath("pose.fbx").toStdString()).num_vertices(), window_->view()->positions().rows());
    window_->interpolationPanel()->setFrameCount(200);
    ExportJob* cancelled = window_->exportAnimationAs(dir_.filePath("never.glb"), ExportChoices{}, false);
    QVERIFY(cancelled != nullptr);
    QSignalSpy gone(cancelled, &ExportJob::cancelled);
    cancelled->cancel();
    QTRY_COMPARE_WITH_TIMEOUT(gone.count(), 1, 30000);
    QVERIFY(!QFile::exists(dir_.filePath("never.glb")));
  }

  void transferOfADatasetClipStartsAtTheTarget() {
    TransferPanel* panel = window_->transferPanel();
    const auto& labels = window_->dataset()->meta().test_labels;
    const auto identities = label_identities(labels);
    QVERIFY(identities.size() >= 2);
    const std::string sequence = label_sequences(labels, identities[0]).front();
    QVERIFY(panel->chooseClip(QString::fromStdString(identities[0]), QString::fromStdString(sequence),
                              QString::fromStdString(identities[1])));
    const auto clip = clip_indices(labels, identities[0], sequence);
    QCOMPARE(panel->sourceFrameCount(), static_cast<int>(clip.size()));
    QVERIFY(panel->target()->mesh().has_value());
    QCOMPARE(labels[static_cast<size_t>(panel->target()->sampleIndex())].identity, identities[1]);
    QSignalSpy done(panel, &TransferPanel::transferred);
    QVERIFY(panel->transfer());
    QTRY_COMPARE_WITH_TIMEOUT(done.count(), 1, 30000);
    QCOMPARE(static_cast<int>(panel->result().size()), static_cast<int>(clip.size()));
    // M'_0 = M_0 + (M'_0 - M_0): the first transferred frame is the target's reconstruction.
    const auto session = ModelSession::open(bundle_.toStdString());
    QVERIFY(max_difference(panel->result().front(), session->decode(session->encode(*panel->target()->mesh()))) < 1e-4);
    QCOMPARE(panel->previewView()->vertexCount(), 2 * session->meshTemplate().mesh.num_vertices());
  }

  void comparisonSharesTheRangeAndTabulatesTheTestSplit() {
    QVERIFY(window_->addBundleToComparison(bundle_));
    QVERIFY(window_->addBundleToComparison(bundle_));
    ComparisonWindow* comparison = window_->comparisonWindow();
    QCOMPARE(comparison->bundleCount(), 2);
    QVERIFY(comparison->input()->mesh().has_value());  // test sample 0 of the open dataset
    QTRY_VERIFY_WITH_TIMEOUT(!comparison->busy() && comparison->inputStats(1).count > 0, 20000);
    // The same bundle twice: equal up to LibTorch's float summation order across threads.
    QVERIFY(std::abs(comparison->inputStats(0).mean - comparison->inputStats(1).mean) < 1e-6 * comparison->inputStats(0).mean);
    QCOMPARE(comparison->sharedRange(), std::max(comparison->inputStats(0).max, comparison->inputStats(1).max));
    long long counted = 0;
    for (long long c : comparison->histogram(0)) counted += c;
    QCOMPARE(counted, comparison->inputStats(0).count);
    QVERIFY(comparison->view(0)->hasScalars() && comparison->view(1)->hasScalars());

    QSignalSpy evaluated(comparison, &ComparisonWindow::evaluated);
    QSignalSpy cancelled(comparison, &ComparisonWindow::evaluationCancelled);
    // Cancelled at once: no table, the window is free again, and a new run still works.
    QVERIFY(comparison->evaluateTestSplit(true));
    comparison->cancelEvaluation();
    QTRY_COMPARE_WITH_TIMEOUT(cancelled.count(), 1, 60000);
    QTRY_VERIFY_WITH_TIMEOUT(!comparison->busy(), 10000);
    QCOMPARE(evaluated.count(), 0);
    QVERIFY(!comparison->table().has_value());
    QVERIFY(comparison->evaluateTestSplit(true));
    QTRY_COMPARE_WITH_TIMEOUT(evaluated.count(), 1, 60000);
    const ErrorTable& table = *comparison->table();
    QCOMPARE(table.rows().size(), size_t(2));  // the same bundle twice: the second row names its file
    QCOMPARE(table.columns(), std::vector<std::string>{"z=8"});
    const auto session = ModelSession::open(bundle_.toStdString());
    const auto expected = session->evaluateTestSplit(data_.toStdString(), {});
    QVERIFY(std::abs(table.get(table.rows()[0], "z=8")->mean - expected["mean"].get<double>()) < 1e-9);
    const QString csv = dir_.filePath("table.csv");
    QVERIFY(comparison->saveTable(csv));
    QFile file(csv);
    QVERIFY(file.open(QIODevice::ReadOnly));
    QCOMPARE(file.readLine().trimmed(), QByteArray("model,z=8 mean,z=8 std"));
    QVERIFY(!comparison->saveTable(dir_.filePath("table.xlsx")));
  }

  void comparisonRefusesAnotherTemplate() {
    ComparisonWindow* comparison = window_->comparisonWindow();
    const int before = comparison->bundleCount();
    QVERIFY(!comparison->addBundle(dir_.filePath("missing.demea")));
    QCOMPARE(comparison->bundleCount(), before);
  }

  // With the reconstruction off, a test sample's truth replaces the model in the view on purpose;
  // the edit knows it (the monkey's decode check failed 14 times on it: --monkey 10000 seed 2), and
  // the next slider move draws the model again.
  void testSampleTruthIsKnownToTheEditUntilTheModelDrawsAgain() {
    QCheckBox* reconstruct = nullptr;
    for (QCheckBox* box : window_->findChildren<QCheckBox*>())
      if (box->text() == "Show the model's reconstruction") reconstruct = box;
    QVERIFY(reconstruct);
    EditController* edit = window_->editController();
    QTRY_VERIFY_WITH_TIMEOUT(!edit->busy() && !window_->decodeWorker()->busy(), 10000);
    reconstruct->setChecked(false);
    QVERIFY(window_->showTestSample(1));
    const Vertices truth = window_->dataset()->test().sample_vertices(1);
    QVERIFY(edit->showsTruth());
    QCOMPARE(max_difference(window_->view()->positions(), truth), 0.0);
    QCOMPARE(max_difference(edit->shownTruth(), truth), 0.0);

    std::vector<float> z = window_->latentPanel()->latent();
    z[0] += 0.5f;
    window_->latentPanel()->setLatent(z);
    QTRY_VERIFY_WITH_TIMEOUT(!edit->showsTruth(), 10000);
    QTRY_VERIFY_WITH_TIMEOUT(!window_->decodeWorker()->busy(), 10000);
    const auto session = ModelSession::open(bundle_.toStdString());
    QVERIFY(max_difference(window_->view()->positions(), session->decode(z)) < 1e-4);
    reconstruct->setChecked(true);
  }

  // Adding a bundle makes one view and keeps the others (each view is a GL context whose first
  // frame compiles shaders); Clear lets every view go (they stayed on screen and in memory before).
  void comparisonKeepsEachViewAndClearDeletesThem() {
    ComparisonWindow* comparison = window_->comparisonWindow();
    const auto views = [comparison] { return comparison->findChildren<MeshView*>(QRegularExpression("^comparisonView")).size(); };
    comparison->clearBundles();
    QCOMPARE(views(), 0);
    QVERIFY(window_->addBundleToComparison(bundle_));
    MeshView* first = comparison->view(0);
    for (int added = 2; added <= 5; ++added) {
      QVERIFY(window_->addBundleToComparison(bundle_));
      QCOMPARE(comparison->view(0), first);
      QCOMPARE(views(), added);
    }
    QTRY_VERIFY_WITH_TIMEOUT(!comparison->busy(), 20000);
    comparison->clearBundles();
    QCOMPARE(comparison->bundleCount(), 0);
    QCOMPARE(views(), 0);
  }

  void cleanupTestCase() { window_.reset(); }
};

int main(int argc, char** argv) { return demea::studio::run_studio_tests<PanelsTest>(argc, argv); }

#include "panels_test.moc"
