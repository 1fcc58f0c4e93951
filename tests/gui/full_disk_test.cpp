// Studio on a full disk (issue 17): an export and a session save to a file system that refuses to
// grow a file past half its previous size (RLIMIT_FSIZE with SIGXFSZ ignored, as engine_cli_full_disk_test does)
// show a warning dialog naming the file and the system's reason, leave the previous file byte for
// byte and nothing beside it, and Studio goes on working: the next slider move decodes, and with
// room again the same export and save succeed. Runs on the shipped bundle.
#include <QDir>
#include <QFile>
#include <QMessageBox>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTimer>
#include <QtTest>
#include <sys/resource.h>

#include <csignal>
#include <memory>

#include "workers/decode_worker.hpp"
#include "export_choices.hpp"
#include "workers/export_job.hpp"
#include "panels/latent_panel.hpp"
#include "main_window.hpp"
#include "views/mesh_view.hpp"
#include "message_box_answerer.hpp"
#include "studio_test_main.hpp"

using namespace demea::studio;

namespace {

QByteArray read_bytes(const QString& path) {
  QFile file(path);
  return file.open(QIODevice::ReadOnly) ? file.readAll() : QByteArray();
}

// Files of the process may not grow past `bytes` while it lives (the soft limit only, so that
// the destructor can lift it again).
struct FullDisk {
  rlimit before{};
  explicit FullDisk(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &before);
    const rlimit limit{bytes, before.rlim_max};
    ::setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FullDisk() { ::setrlimit(RLIMIT_FSIZE, &before); }
};

}  // namespace

class FullDiskTest : public QObject {
  Q_OBJECT
 private:
  QTemporaryDir dir_;
  std::unique_ptr<MainWindow> window_;
  QTimer answerer_;
  QStringList dialogs_;  // the text of every warning dialog, answered with OK

  // Moves latent dimension 0 and waits until the new mesh is shown.
  bool moveSlider(float value) {
    const long long before = window_->decodeWorker()->decodesRun();
    window_->latentPanel()->setValue(0, value);
    QElapsedTimer timer;
    timer.start();
    while ((window_->decodeWorker()->decodesRun() == before || window_->decodeWorker()->busy()) && timer.elapsed() < 20000)
      QTest::qWait(10);
    QTest::qWait(50);
    return window_->decodeWorker()->decodesRun() > before;
  }
  // The files in the folder, hidden ones (a writer's temporary) included.
  QStringList entries() const {
    return QDir(dir_.path()).entryList(QDir::Files | QDir::Hidden | QDir::NoDotAndDotDot, QDir::Name);
  }
  bool exportMesh(const QString& path) {
    ExportJob* job = window_->exportMeshAs(path, ExportChoices{}, false);
    if (!job) return false;
    QSignalSpy finished(job, &ExportJob::finished), failed(job, &ExportJob::failed);
    QElapsedTimer timer;
    timer.start();
    while (finished.isEmpty() && failed.isEmpty() && timer.elapsed() < 30000) QTest::qWait(10);
    return !finished.isEmpty();
  }

 private slots:
  void initTestCase() {
    QStandardPaths::setTestModeEnabled(true);
    std::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG instead of killing Studio
    QVERIFY(dir_.isValid());
    if (MainWindow::demoModelPath().isEmpty()) QSKIP("no shipped demo bundle");
    window_ = std::make_unique<MainWindow>();  // not headless: errors are dialogs, as a user sees them
    window_->resize(1100, 800);
    window_->show();
    QVERIFY(QTest::qWaitForWindowExposed(window_.get()));
    QVERIFY(window_->openBundle(MainWindow::demoModelPath()));
    QVERIFY(window_->decodeWorker()->waitForIdle(20000));
    answer_message_boxes(answerer_, dialogs_);
  }

  void exportToAFullDiskShowsTheErrorAndKeepsThePreviousFile() {
    const QString path = dir_.filePath("hand.obj");
    QVERIFY(exportMesh(path));
    const QByteArray before = read_bytes(path);
    QVERIFY(before.size() > 256);
    QVERIFY(moveSlider(1.5f));
    {
      const FullDisk full(static_cast<rlim_t>(before.size() / 2));  // full halfway through the write
      ExportJob* job = window_->exportMeshAs(path, ExportChoices{}, false);
      QVERIFY(job);
      QTRY_COMPARE_WITH_TIMEOUT(dialogs_.size(), 1, 30000);
    }
    QVERIFY2(dialogs_.last().contains(path) && dialogs_.last().contains("File too large"), qPrintable(dialogs_.last()));
    QCOMPARE(window_->lastError(), dialogs_.last());
    QCOMPARE(read_bytes(path), before);
    QCOMPARE(entries(), QStringList{"hand.obj"});
  }

  void sessionSaveToAFullDiskShowsTheErrorAndKeepsThePreviousSession() {
    const QString path = dir_.filePath("pose.demea-session");
    QVERIFY(window_->saveSession(path));
    const QByteArray before = read_bytes(path);
    QVERIFY(before.size() > 256);
    QVERIFY(moveSlider(-1.5f));
    const qsizetype shown = dialogs_.size();
    {
      const FullDisk full(static_cast<rlim_t>(before.size() / 2));  // full halfway through the write
      QVERIFY(!window_->saveSession(path));
    }
    QCOMPARE(dialogs_.size(), shown + 1);
    QVERIFY2(dialogs_.last().contains(path) && dialogs_.last().contains("File too large"), qPrintable(dialogs_.last()));
    QCOMPARE(read_bytes(path), before);
    QCOMPARE(entries(), (QStringList{"hand.obj", "pose.demea-session"}));
  }

  // A screenshot goes through a temporary as well: a full disk used to truncate the previous PNG
  // (QImage::save writes in place), and Qt's PNG writer leaked an image per failed write.
  void screenshotToAFullDiskShowsTheErrorAndKeepsThePreviousFile() {
    const QString path = dir_.filePath("view.png");
    QVERIFY(window_->view()->saveScreenshot(path));
    const QByteArray before = read_bytes(path);
    QVERIFY(before.size() > 1024);
    QVERIFY(moveSlider(-0.75f));
    QString error;
    {
      const FullDisk full(static_cast<rlim_t>(before.size() / 2));
      QVERIFY(!window_->view()->saveScreenshot(path, &error));
    }
    QVERIFY2(error.contains(path) && error.contains("File too large"), qPrintable(error));
    QCOMPARE(read_bytes(path), before);
    QCOMPARE(entries(), (QStringList{"hand.obj", "pose.demea-session", "view.png"}));
    QVERIFY(window_->view()->saveScreenshot(path));
    QVERIFY(read_bytes(path) != before);
  }

  // With room again the same window decodes, exports and saves as before.
  void studioKeepsWorkingAfterwards() {
    const QString mesh = dir_.filePath("hand.obj"), session = dir_.filePath("pose.demea-session");
    const QByteArray old_mesh = read_bytes(mesh), old_session = read_bytes(session);
    QVERIFY(moveSlider(0.75f));
    const qsizetype shown = dialogs_.size();
    QVERIFY(exportMesh(mesh));
    QVERIFY(window_->saveSession(session));
    QCOMPARE(dialogs_.size(), shown);
    QVERIFY(read_bytes(mesh) != old_mesh && read_bytes(session) != old_session);
    QCOMPARE(entries(), (QStringList{"hand.obj", "pose.demea-session", "view.png"}));
  }

  void cleanupTestCase() { window_.reset(); }
};

int main(int argc, char** argv) { return demea::studio::run_studio_tests<FullDiskTest>(argc, argv); }

#include "full_disk_test.moc"
