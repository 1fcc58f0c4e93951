// MainWindow: a model's missing test set (split from main_window.cpp). When a bundle's dataset is
// not on this machine and its provenance says how it was generated, the test-set dock offers to
// regenerate it into the user's data folder or a chosen one; the work runs in the background
// (DatasetRegenerationJob) behind a progress dialog with Cancel.
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QPointer>
#include <QProgressDialog>
#include <QPushButton>
#include <QStandardPaths>
#include <QStatusBar>
#include <QVBoxLayout>

#include "main_window.hpp"
#include "model_session.hpp"
#include "workers/dataset_regeneration_job.hpp"

namespace demea::studio {

std::optional<DatasetRecipe> MainWindow::missingDatasetRecipe() const {
#if DEMEA_STUDIO_WITH_MODEL
  if (!session_ || dataset_) return std::nullopt;
  const nlohmann::json& facts = session_->info().dataset;
  if (!facts.is_object()) return std::nullopt;
  const std::string dir = facts.value("dir", std::string());
  // A shared bundle names its dataset's folder only (demea bundle share): never looked up
  // relative to wherever Studio was started.
  const QString folder = QString::fromStdString(dir);
  if (QDir::isAbsolutePath(folder) && QFileInfo::exists(QDir(folder).filePath("meta.json"))) return std::nullopt;
  return dataset_recipe(facts.value("provenance", nlohmann::json::object()));
#else
  return std::nullopt;
#endif
}

QString MainWindow::regeneratedDatasetDir() const {
  const auto recipe = missingDatasetRecipe();
  if (!recipe) return {};
  return QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation))
      .filePath("datasets/" + QString::fromStdString(recipe->folder_name()));
}

void MainWindow::buildDatasetOffer(QWidget* parent, QVBoxLayout* layout) {
  dataset_offer_ = new QWidget(parent);
  dataset_offer_->setObjectName("missingDatasetOffer");
  auto* offer_layout = new QVBoxLayout(dataset_offer_);
  offer_layout->setContentsMargins(0, 0, 0, 0);
  dataset_offer_label_ = new QLabel(dataset_offer_);
  dataset_offer_label_->setWordWrap(true);
  offer_layout->addWidget(dataset_offer_label_);
  auto* buttons = new QHBoxLayout;
  auto* regenerate = new QPushButton(tr("Regenerate test set"), dataset_offer_);
  regenerate->setObjectName("regenerateDataset");
  auto* choose = new QPushButton(tr("Choose folder…"), dataset_offer_);
  buttons->addWidget(regenerate);
  buttons->addWidget(choose);
  offer_layout->addLayout(buttons);
  layout->addWidget(dataset_offer_);
  dataset_offer_->hide();
  connect(regenerate, &QPushButton::clicked, this, [this] { regenerateDataset(); });
  connect(choose, &QPushButton::clicked, this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, tr("Folder for the test set, or a dataset folder"));
    if (dir.isEmpty()) return;
    if (QFileInfo::exists(QDir(dir).filePath("meta.json"))) openDataset(dir);
    else regenerateDataset(dir);
  });
}

void MainWindow::updateDatasetOffer() {
  const auto recipe = missingDatasetRecipe();
  if (recipe && dataset_matches_recipe(regeneratedDatasetDir().toStdString(), *recipe)) {
    openDataset(regeneratedDatasetDir());  // regenerated on an earlier start
    return;
  }
  if (dataset_offer_) dataset_offer_->setVisible(recipe.has_value());
  if (!recipe) return;
  dataset_offer_label_->setText(
      tr("This model's test set is not on this machine. Its provenance says how it was made:\n%1\n"
         "Regenerate it (about %2 samples) into %3?")
          .arg(QString::fromStdString(recipe->command_line()))
          .arg(recipe->count)
          .arg(QDir::toNativeSeparators(regeneratedDatasetDir())));
  statusBar()->showMessage(tr("The model's test set is missing; the Test set dock offers to regenerate it"));
}

bool MainWindow::regeneratingDataset() const { return regeneration_ && regeneration_->running(); }

bool MainWindow::regenerateDataset(const QString& chosen_dir) {
  const auto recipe = missingDatasetRecipe();
  if (!recipe || regeneratingDataset()) return false;
  const QString dir = chosen_dir.isEmpty() ? regeneratedDatasetDir() : chosen_dir;
  if (!regeneration_) regeneration_ = new DatasetRegenerationJob(this);
  regeneration_->disconnect(this);
  if (!regeneration_->start(*recipe, dir)) return false;
  auto* dialog = new QProgressDialog(tr("Regenerating the test set into %1…").arg(QDir::toNativeSeparators(dir)),
                                     tr("Cancel"), 0, 100, this);
  dialog->setObjectName("datasetRegenerationProgress");
  dialog->setWindowTitle(tr("Regenerate test set"));
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  dialog->setAutoClose(false);
  dialog->setAutoReset(false);
  dialog->setMinimumDuration(0);
  dialog->show();
  QPointer<QProgressDialog> guard(dialog);
  connect(dialog, &QProgressDialog::canceled, regeneration_, &DatasetRegenerationJob::cancel);
  connect(regeneration_, &DatasetRegenerationJob::progressed, this, [guard](long long done, long long total) {
    if (guard && total > 0) guard->setValue(static_cast<int>(100 * done / total));
  });
  const auto close = [guard] {
    if (guard) guard->close();
  };
  connect(regeneration_, &DatasetRegenerationJob::finished, this, [this, close](const QString& written) {
    close();
    if (openDataset(written)) {
      if (dataset_offer_) dataset_offer_->hide();
      statusBar()->showMessage(tr("Regenerated the test set into %1").arg(written));
    }
  });
  connect(regeneration_, &DatasetRegenerationJob::failed, this, [this, close](const QString& message) {
    close();
    showError(tr("Cannot regenerate the test set"), message);
  });
  connect(regeneration_, &DatasetRegenerationJob::cancelled, this, [this, close] {
    close();
    statusBar()->showMessage(tr("Regenerating the test set was cancelled; nothing was written"));
  });
  return true;
}

}  // namespace demea::studio
