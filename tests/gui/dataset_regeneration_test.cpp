// First start with a model whose test set is not on this machine (the shipped demo models on a
// fresh install): the test-set dock offers to regenerate it from the bundle's provenance, the
// work runs behind a progress dialog, the regenerated set is the one the model was trained on,
// it opens, and a later start finds it in the user's data folder. The bundle facts show the
// provenance as fields. The gui_regeneration_bundle fixture trains a small bundle and moves its
// dataset away (DEMEA_TEST_BUNDLE, DEMEA_TEST_ORIGINAL_DATA).
#include <QDir>
#include <QFile>
#include <QProgressDialog>
#include <QPushButton>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTextBrowser>
#include <QtTest>

#include "main_window.hpp"
#include "studio_test_main.hpp"

using namespace demea::studio;

namespace {

constexpr int kRegenerationTimeoutMs = 60000;

QByteArray slurp(const QString& path) {
  QFile file(path);
  return file.open(QIODevice::ReadOnly) ? file.readAll() : QByteArray();
}

}  // namespace

class DatasetRegenerationTest : public QObject {
  Q_OBJECT
 private:
  QString bundle_, original_;
  QTemporaryDir dir_;

 private slots:
  void initTestCase() {
    QStandardPaths::setTestModeEnabled(true);  // the user data folder is a test one
    bundle_ = qEnvironmentVariable("DEMEA_TEST_BUNDLE");
    original_ = qEnvironmentVariable("DEMEA_TEST_ORIGINAL_DATA");
    QVERIFY2(QFile::exists(bundle_) && QFile::exists(original_ + "/test.npy"),
             "run through ctest: the gui_regeneration_bundle fixture makes DEMEA_TEST_BUNDLE");
    QVERIFY(dir_.isValid());
  }

  void offersToRegenerateAndShowsProvenanceAsFields() {
    MainWindow window;
    window.show();
    QVERIFY(window.openBundle(bundle_));
    auto* offer = window.findChild<QWidget*>("missingDatasetOffer");
    QVERIFY(offer && offer->isVisibleTo(&window));
    QVERIFY(!window.dataset());
    const QString facts = window.findChild<QTextBrowser*>("facts")->toPlainText();
    QVERIFY2(facts.contains("Provenance: seed") && facts.contains("Provenance: generator") &&
                 facts.contains("demea data hand") && facts.contains("(not on this machine)"),
             qPrintable(facts));
    QVERIFY2(!facts.contains("{\""), "provenance or test errors shown as raw JSON");
    QVERIFY2(facts.contains("Test artifacts edge change p99"), qPrintable(facts));
  }

  void regeneratesTheTrainingSetIntoAChosenFolderBehindAProgressDialog() {
    MainWindow window;
    window.show();
    QVERIFY(window.openBundle(bundle_));
    const QString target = dir_.filePath("chosen/hand");
    QVERIFY(window.regenerateDataset(target));
    QVERIFY(window.regeneratingDataset());
    QVERIFY(!window.regenerateDataset(target));  // one at a time
    QVERIFY(window.findChild<QProgressDialog*>("datasetRegenerationProgress"));
    QTRY_VERIFY_WITH_TIMEOUT(!window.regeneratingDataset() && window.dataset(), kRegenerationTimeoutMs);
    QCOMPARE(slurp(target + "/test.npy"), slurp(original_ + "/test.npy"));
    QCOMPARE(slurp(target + "/train.npy"), slurp(original_ + "/train.npy"));
    QVERIFY(window.dataset()->test().samples() > 0);
    QVERIFY(!window.findChild<QWidget*>("missingDatasetOffer")->isVisibleTo(&window));
    QTRY_VERIFY(!window.findChild<QProgressDialog*>("datasetRegenerationProgress"));
  }

  void aLaterStartOpensTheSetRegeneratedIntoTheUserDataFolder() {
    QString regenerated;
    {
      MainWindow window;
      window.show();
      QVERIFY(window.openBundle(bundle_));
      regenerated = window.regeneratedDatasetDir();
      QVERIFY2(regenerated.startsWith(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation)),
               qPrintable(regenerated));
      QDir(regenerated).removeRecursively();
      QVERIFY(window.regenerateDataset());
      QTRY_VERIFY_WITH_TIMEOUT(!window.regeneratingDataset() && window.dataset(), kRegenerationTimeoutMs);
    }
    MainWindow later;
    later.show();
    QVERIFY(later.openBundle(bundle_));
    QVERIFY(later.dataset());
    QVERIFY(!later.findChild<QWidget*>("missingDatasetOffer")->isVisibleTo(&later));
    QDir(regenerated).removeRecursively();
  }
};

int main(int argc, char** argv) { return run_studio_tests<DatasetRegenerationTest>(argc, argv); }

#include "dataset_regeneration_test.moc"
