// File > New model from character on real assets from Debian's assimp-testmodels: the dialog runs
// demea::build_character_model in the background, shows its stages and the loss curve, opens the
// new bundle, cancels cleanly, and names the file when an asset has no skin.
// DEMEA_CHARACTER_SCREENSHOT=FILE.png saves the dialog during training.
#include <QApplication>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QtTest>

#include "workers/character_build_job.hpp"
#include "panels/latent_panel.hpp"
#include "dialogs/loss_curve_chart.hpp"
#include "main_window.hpp"
#include "dialogs/new_character_model_dialog.hpp"
#include "studio_cli.hpp"
#include "studio_test_main.hpp"
#include "vtk_gl_widget.hpp"

using namespace demea;
using namespace demea::studio;

namespace {

const QString kSkinnedAsset = "/usr/share/assimp/models/X/BCN_Epileptic.X";
const QString kAssetWithoutBones = "/usr/share/assimp/models/BLEND/HUMAN.blend";
const int kBuildTimeoutMs = scaled_wait_ms(120000);

CharacterBuildRequest small_request(const QString& asset, const QString& bundle, int epochs) {
  CharacterBuildRequest request;
  request.asset = asset;
  request.bundle = bundle;
  request.options.poses = 60;
  request.options.training.epochs = epochs;
  request.options.training.network.model = "demea";
  request.options.training.network.latent = 8;
  return request;
}

}  // namespace

class CharacterTest : public QObject {
  Q_OBJECT
 private:
  QTemporaryDir dir_;
  std::unique_ptr<MainWindow> window_;

 private slots:
  void initTestCase() {
    QStandardPaths::setTestModeEnabled(true);
    QVERIFY2(QFile::exists(kSkinnedAsset) && QFile::exists(kAssetWithoutBones),
             "assimp-testmodels is missing (packaging/install-deps.sh installs it)");
    QVERIFY(dir_.isValid());
    window_ = std::make_unique<MainWindow>();
    window_->setHeadless(true);
    window_->resize(1200, 800);
    window_->show();
    QVERIFY(QTest::qWaitForWindowExposed(window_.get()));
  }

  void readsTheTrainingsLossCurve() {
    const QString path = dir_.filePath("curve.loss.csv");
    QFile file(path);
    QVERIFY(file.open(QIODevice::WriteOnly));
    file.write("epoch,train_loss,val_error\n1,0.5,0.02\n2,0.25,0.01\nbroken\n");
    file.close();
    const auto curve = read_loss_curve(path);
    QCOMPARE(curve.size(), size_t{2});
    QCOMPARE(curve[1].epoch, 2);
    QCOMPARE(curve[1].train_loss, 0.25);
    QCOMPARE(curve[1].val_error, 0.01);
    QVERIFY(read_loss_curve(dir_.filePath("missing.loss.csv")).empty());
  }

  void formProposesABundleBesideTheAssetOrInDocuments() {
    NewCharacterModelDialog* dialog = window_->newCharacterModelDialog();
    QVERIFY(dialog);
    auto* asset = dialog->findChild<QLineEdit*>("characterAsset");
    auto* bundle = dialog->findChild<QLineEdit*>("characterBundle");
    QVERIFY(asset && bundle);
    const QString writable = dir_.filePath("hero.fbx");
    asset->setText(writable);
    QCOMPARE(bundle->text(), dir_.filePath("hero.demea"));
    asset->setText(kSkinnedAsset);  // /usr/share is writable for root only
    const QFileInfo asset_folder(QFileInfo(kSkinnedAsset).absolutePath());
    const QString folder = asset_folder.isWritable() ? asset_folder.absoluteFilePath()
                                                     : QStandardPaths::writableLocation(QStandardPaths::DocumentsLocation);
    QCOMPARE(bundle->text(), QDir(folder).filePath("BCN_Epileptic.demea"));
    bundle->clear();
    QTest::keyClicks(bundle, dir_.filePath("mine.demea"));  // the user's choice: it stops following the asset
    asset->setText(writable);
    QCOMPARE(bundle->text(), dir_.filePath("mine.demea"));
    const CharacterBuildRequest request = dialog->request();
    QCOMPARE(request.options.poses, 2000);
    QCOMPARE(request.options.training.epochs, 50);
    QCOMPARE(request.options.training.network.model, std::string("demea"));
    QCOMPARE(request.options.training.network.latent, 0);  // chosen from the poses
    QCOMPARE(request.options.units, std::string("m"));
  }

  void missingAssetIsRefusedByName() {
    NewCharacterModelDialog* dialog = window_->newCharacterModelDialog();
    const QString missing = dir_.filePath("nobody.fbx");
    dialog->setRequest(small_request(missing, dir_.filePath("nobody.demea"), 1));
    QVERIFY(!dialog->startBuild());
    QVERIFY(window_->lastError().contains(missing));
    QVERIFY(!dialog->showsProgress());
  }

  void buildsTheBundleAndOpensIt() {
    NewCharacterModelDialog* dialog = window_->newCharacterModelDialog();
    dialog->show();
    const QString bundle = dir_.filePath("bcn.demea");
    const QString before = window_->documentPath();
    QStringList stages;
    QObject listener;  // ends the connection when the test returns
    connect(dialog->job(), &CharacterBuildJob::stateChanged, &listener, [&] {
      if (stages.isEmpty() || stages.back() != dialog->stageText()) stages << dialog->stageText();
    });
    QSignalSpy built(dialog, &NewCharacterModelDialog::modelBuilt);
    dialog->setRequest(small_request(kSkinnedAsset, bundle, 1));
    QVERIFY(dialog->startBuild());
    QVERIFY(dialog->showsProgress());
    QVERIFY(dialog->job()->running());
    QVERIFY(!dialog->startBuild());  // one build at a time
    QVERIFY(built.wait(kBuildTimeoutMs));
    QCOMPARE(built.first().at(0).toString(), bundle);
    QVERIFY(built.first().at(1).toString().contains("test error"));
    QVERIFY(QFileInfo(bundle).size() > 0);
    QCOMPARE(window_->documentPath(), bundle);
    QVERIFY(window_->documentPath() != before);
    QVERIFY(window_->hasModel());
    QCOMPARE(window_->latentPanel()->latent().size(), size_t{8});
    QVERIFY(!dialog->isVisible());
    QCOMPARE(dialog->job()->lossCurve().size(), size_t{1});
    QCOMPARE(dialog->lossChart()->pointCount(), 1);
    // The stages showed in order, ending with the training. A stage shorter than a poll may pass
    // between two polls: on an idle machine even the first (60 poses) does, so which stage shows
    // first is not fixed.
    QVERIFY2(stages.size() >= 2, qPrintable(stages.join(" | ")));
    for (int i = 1; i < stages.size(); ++i) QVERIFY2(stages[i - 1] < stages[i], qPrintable(stages.join(" | ")));
    QVERIFY(stages.back().contains("4 of 4"));
    QVERIFY(stages.back().contains("Training"));
  }

  void cancelDuringTrainingKeepsTheWindowUsable() {
    const QString opened = window_->documentPath();
    NewCharacterModelDialog* dialog = window_->newCharacterModelDialog();
    dialog->show();
    QVERIFY(QTest::qWaitForWindowExposed(dialog));
    QSignalSpy cancelled(dialog->job(), &CharacterBuildJob::cancelled);
    QSignalSpy built(dialog, &NewCharacterModelDialog::modelBuilt);
    // More epochs than the test waits for: the build is still training when Cancel comes (a
    // screenshot wants a readable epoch axis).
    const bool screenshot = qEnvironmentVariableIsSet("DEMEA_CHARACTER_SCREENSHOT");
    dialog->setRequest(small_request(kSkinnedAsset, dir_.filePath("cancelled.demea"), screenshot ? 40 : 5000));
    QVERIFY(dialog->startBuild());
    // The loss curve grows while the training runs.
    const size_t wanted_points = screenshot ? 14 : 2;
    QTRY_VERIFY_WITH_TIMEOUT(dialog->job()->lossCurve().size() >= wanted_points, kBuildTimeoutMs);
    QVERIFY(dialog->job()->running());
    QCOMPARE(dialog->job()->state().stage, CharacterStage::Training);
    QTRY_VERIFY(dialog->lossChart()->pointCount() >= static_cast<int>(wanted_points));
    if (screenshot) {
      QTest::qWait(2 * CharacterBuildJob::kPollMs);
      QVERIFY(dialog->grab().save(qEnvironmentVariable("DEMEA_CHARACTER_SCREENSHOT")));
    }
    auto* cancel = dialog->findChild<QPushButton*>("cancelCharacterBuild");
    QVERIFY(cancel && cancel->isEnabled());
    QTest::mouseClick(cancel, Qt::LeftButton);
    QVERIFY(!cancel->isEnabled());
    QVERIFY(cancelled.wait(30000));
    QVERIFY(!dialog->job()->running());
    QVERIFY(built.isEmpty());
    QVERIFY(!dialog->showsProgress());
    QVERIFY(dialog->isVisible());  // back on the form, ready for another try
    QVERIFY(dialog->findChild<QLabel*>("characterFormNote")->text().contains("Cancelled"));
    // The main window still shows what it showed and still works: it opens the bundle of the
    // last epoch the cancelled training finished.
    QCOMPARE(window_->documentPath(), opened);
    QVERIFY(window_->openBundle(dir_.filePath("cancelled.demea")));
    QVERIFY(window_->hasModel());
    window_->latentPanel()->resetAll();
    dialog->close();
    QVERIFY(!dialog->isVisible());
  }

  void assetWithoutBonesNamesTheFile() {
    NewCharacterModelDialog* dialog = window_->newCharacterModelDialog();
    dialog->show();
    const QString opened = window_->documentPath();
    QSignalSpy failed(dialog, &NewCharacterModelDialog::failed);
    dialog->setRequest(small_request(kAssetWithoutBones, dir_.filePath("human.demea"), 1));
    QVERIFY(dialog->startBuild());
    QVERIFY(failed.wait(kBuildTimeoutMs));
    const QString message = failed.first().at(1).toString();
    QVERIFY2(message.contains(kAssetWithoutBones) && message.contains("no skin"), qPrintable(message));
    QVERIFY(failed.first().at(0).toString().contains("HUMAN.blend"));
    QCOMPARE(window_->lastError(), message);  // the main window's message box (stderr when headless)
    QVERIFY(!dialog->showsProgress());
    QVERIFY(!dialog->job()->running());
    QCOMPARE(window_->documentPath(), opened);
    // Found by --monkey (issue 31): the failed build left its empty work folder beside the bundle.
    QVERIFY(!QFileInfo::exists(dir_.filePath("human.demea.work")));
    dialog->close();
  }

  void closingTheWindowDuringABuildStopsIt() {
    auto window = std::make_unique<MainWindow>();
    window->setHeadless(true);
    NewCharacterModelDialog* dialog = window->newCharacterModelDialog();
    dialog->setRequest(small_request(kSkinnedAsset, dir_.filePath("closed.demea"), 5000));
    QVERIFY(dialog->startBuild());
    QTRY_VERIFY_WITH_TIMEOUT(dialog->job()->state().started, kBuildTimeoutMs);
    window.reset();  // the job cancels and waits for the engine; nothing comes back to a dead window
    QTest::qWait(200);
  }

  void cleanupTestCase() { window_.reset(); }
};

int main(int argc, char** argv) { return demea::studio::run_studio_tests<CharacterTest>(argc, argv); }

#include "character_test.moc"
