#include "dialogs/new_character_model_dialog.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDir>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QStackedWidget>
#include <QVBoxLayout>
#include <algorithm>
#include <memory>

#include "dialogs/loss_curve_chart.hpp"

namespace demea::studio {

namespace {

constexpr int kStageCount = 4;
constexpr CharacterStage kStages[kStageCount] = {CharacterStage::Poses, CharacterStage::Check, CharacterStage::Template,
                                                 CharacterStage::Training};

QString stage_title(CharacterStage stage) {
  switch (stage) {
    case CharacterStage::Poses: return QObject::tr("Posing the rig");
    case CharacterStage::Check: return QObject::tr("Checking the dataset");
    case CharacterStage::Template: return QObject::tr("Building the template");
    case CharacterStage::Training: return QObject::tr("Training");
    case CharacterStage::Baseline: return QObject::tr("Training the CA baseline");
  }
  return {};
}

QString elapsed_text(qint64 ms) {
  const qint64 s = ms / 1000;
  return QString("%1:%2").arg(s / 60).arg(s % 60, 2, 10, QChar('0'));
}

QWidget* row_with_browse(QLineEdit* edit, QPushButton* browse, QWidget* parent) {
  auto* row = new QWidget(parent);
  auto* layout = new QHBoxLayout(row);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(edit, 1);
  layout->addWidget(browse);
  return row;
}

}  // namespace

const char* const NewCharacterModelDialog::kAssetFilter =
    "Rigged assets (*.fbx *.glb *.gltf *.dae *.x *.blend *.iqm *.md5mesh *.ms3d *.b3d *.smd *.ogex);;All files (*)";

NewCharacterModelDialog::NewCharacterModelDialog(QWidget* parent) : QDialog(parent) {
  setWindowTitle(tr("New model from character"));
  job_ = new CharacterBuildJob(this);
  pages_ = new QStackedWidget(this);
  pages_->addWidget(buildFormPage());
  pages_->addWidget(buildProgressPage());
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(pages_);

  connect(job_, &CharacterBuildJob::stateChanged, this, &NewCharacterModelDialog::showJobState);
  connect(job_, &CharacterBuildJob::lossCurveChanged, this, &NewCharacterModelDialog::showLossCurve);
  connect(job_, &CharacterBuildJob::finished, this, [this](const QString& bundle, const QString& summary) {
    showForm(tr("Wrote %1").arg(bundle));
    emit modelBuilt(bundle, summary);
    accept();
  });
  connect(job_, &CharacterBuildJob::failed, this, [this](const QString& message) {
    showForm(tr("The last build failed: %1").arg(message));
    emit failed(tr("Cannot build a model from %1").arg(QFileInfo(job_->request().asset).fileName()), message);
  });
  connect(job_, &CharacterBuildJob::cancelled, this, [this] {
    showForm(job_->state().stage == CharacterStage::Training
                 ? tr("Cancelled. The last finished epoch is kept: “Continue the earlier run” trains on from there.")
                 : tr("Cancelled."));
  });
}

NewCharacterModelDialog::~NewCharacterModelDialog() = default;

QWidget* NewCharacterModelDialog::buildFormPage() {
  auto* page = new QWidget(this);
  auto* form = new QFormLayout;
  asset_ = new QLineEdit(page);
  asset_->setObjectName("characterAsset");
  asset_->setPlaceholderText(tr("a rigged character: FBX, glTF, COLLADA, X, Blend, IQM…"));
  auto* browse_asset = new QPushButton(tr("Browse…"), page);
  form->addRow(tr("&Asset:"), row_with_browse(asset_, browse_asset, page));
  bundle_ = new QLineEdit(page);
  bundle_->setObjectName("characterBundle");
  auto* browse_bundle = new QPushButton(tr("Browse…"), page);
  form->addRow(tr("&Output bundle:"), row_with_browse(bundle_, browse_bundle, page));

  poses_ = new QSpinBox(page);
  poses_->setObjectName("characterPoses");
  poses_->setRange(10, 1000000);
  poses_->setSingleStep(100);
  poses_->setValue(CharacterOptions{}.poses);
  poses_->setToolTip(tr("Posed meshes in all (training and test); the asset's animation frames are among them"));
  form->addRow(tr("&Poses:"), poses_);
  latent_ = new QComboBox(page);
  latent_->setObjectName("characterLatent");
  latent_->addItem(tr("From the poses"), 0);  // demea::choose_latent_size: 99% of the variance
  latent_->addItem("8", 8);
  latent_->addItem("32", 32);
  form->addRow(tr("&Latent size:"), latent_);
  epochs_ = new QSpinBox(page);
  epochs_->setObjectName("characterEpochs");
  epochs_->setRange(1, 100000);
  epochs_->setValue(50);
  form->addRow(tr("&Epochs:"), epochs_);
  model_ = new QComboBox(page);
  model_->setObjectName("characterModel");
  model_->addItem(tr("DEMEA (decoder drives an embedded deformation graph)"), "demea");
  model_->addItem(tr("CA (convolutional autoencoder)"), "ca");
  model_->addItem(tr("MCA"), "mca");
  model_->addItem(tr("FCA"), "fca");
  model_->addItem(tr("FCED (with embedded deformation)"), "fced");
  form->addRow(tr("&Model:"), model_);
  units_ = new QComboBox(page);
  units_->setObjectName("characterUnits");
  for (const char* unit : {"m", "cm", "mm"}) units_->addItem(unit, unit);
  units_->setToolTip(tr("The asset's units, recorded in the bundle (nothing is converted)"));
  form->addRow(tr("Asset &units:"), units_);
  resume_ = new QCheckBox(tr("Continue the earlier run into this bundle (reuse its poses and template)"), page);
  resume_->setObjectName("characterResume");
  form->addRow(QString(), resume_);

  form_note_ = new QLabel(page);
  form_note_->setObjectName("characterFormNote");
  form_note_->setWordWrap(true);
  auto* buttons = new QDialogButtonBox(page);
  build_ = buttons->addButton(tr("&Build model"), QDialogButtonBox::AcceptRole);
  build_->setObjectName("buildCharacterModel");
  build_->setDefault(true);
  buttons->addButton(QDialogButtonBox::Close);
  auto* layout = new QVBoxLayout(page);
  layout->addLayout(form);
  layout->addWidget(new QLabel(tr("The posed dataset and the template go to a folder OUTPUT.work beside the bundle."), page));
  layout->addWidget(form_note_);
  layout->addStretch(1);
  layout->addWidget(buttons);

  connect(browse_asset, &QPushButton::clicked, this, &NewCharacterModelDialog::browseAsset);
  connect(browse_bundle, &QPushButton::clicked, this, &NewCharacterModelDialog::browseBundle);
  connect(asset_, &QLineEdit::textChanged, this, &NewCharacterModelDialog::assetChanged);
  connect(bundle_, &QLineEdit::textEdited, this, [this] { bundle_edited_ = true; });
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  connect(build_, &QPushButton::clicked, this, [this] {
    const QString bundle = request().bundle;
    if (!resume_->isChecked() && QFileInfo::exists(bundle) &&
        QMessageBox::question(this, windowTitle(), tr("%1 exists. Replace it?").arg(bundle)) != QMessageBox::Yes)
      return;
    startBuild();
  });
  return page;
}

QWidget* NewCharacterModelDialog::buildProgressPage() {
  auto* page = new QWidget(this);
  auto* layout = new QVBoxLayout(page);
  heading_ = new QLabel(page);
  heading_->setWordWrap(true);
  layout->addWidget(heading_);
  auto* marks = new QHBoxLayout;
  for (int i = 0; i < kStageCount; ++i) {
    stage_marks_[i] = new QLabel(page);
    marks->addWidget(stage_marks_[i]);
  }
  marks->addStretch(1);
  layout->addLayout(marks);
  stage_ = new QLabel(page);
  stage_->setObjectName("characterStage");
  QFont bold = stage_->font();
  bold.setBold(true);
  stage_->setFont(bold);
  layout->addWidget(stage_);
  bar_ = new QProgressBar(page);
  bar_->setObjectName("characterStageProgress");
  layout->addWidget(bar_);
  status_ = new QLabel(page);
  status_->setObjectName("characterStatus");
  layout->addWidget(status_);
  loss_chart_ = new LossCurveChart(page);
  loss_chart_->setObjectName("characterLossCurve");
  loss_chart_->setMinimumSize(560, 300);
  layout->addWidget(loss_chart_, 1);
  auto* buttons = new QHBoxLayout;
  buttons->addStretch(1);
  cancel_ = new QPushButton(tr("Cancel"), page);
  cancel_->setObjectName("cancelCharacterBuild");
  buttons->addWidget(cancel_);
  layout->addLayout(buttons);
  connect(cancel_, &QPushButton::clicked, this, &NewCharacterModelDialog::cancelBuild);
  return page;
}

CharacterBuildRequest NewCharacterModelDialog::request() const {
  CharacterBuildRequest request;
  request.asset = asset_->text().trimmed();
  request.bundle = bundle_->text().trimmed();
  if (!request.bundle.isEmpty() && !request.bundle.endsWith(".demea", Qt::CaseInsensitive)) request.bundle += ".demea";
  CharacterOptions& options = request.options;
  options.poses = poses_->value();
  options.units = units_->currentData().toString().toStdString();
  options.resume = resume_->isChecked();
  options.training.epochs = epochs_->value();
  options.training.network.model = model_->currentData().toString().toStdString();
  options.training.network.latent = latent_->currentData().toInt();
  if (!options.training.network.uses_edl()) options.training.network.variant.clear();
  return request;
}

void NewCharacterModelDialog::setRequest(const CharacterBuildRequest& request) {
  asset_->setText(request.asset);
  if (!request.bundle.isEmpty()) {
    bundle_->setText(request.bundle);
    bundle_edited_ = true;
  }
  const CharacterOptions& options = request.options;
  poses_->setValue(options.poses);
  epochs_->setValue(options.training.epochs > 0 ? options.training.epochs : 50);
  latent_->setCurrentIndex(std::max(0, latent_->findData(options.training.network.latent)));
  model_->setCurrentIndex(std::max(0, model_->findData(QString::fromStdString(options.training.network.model))));
  units_->setCurrentIndex(std::max(0, units_->findData(QString::fromStdString(options.units))));
  resume_->setChecked(options.resume);
}

bool NewCharacterModelDialog::startBuild() {
  if (job_->running()) return false;
  const CharacterBuildRequest request = this->request();
  const QString title = tr("Cannot build a model");
  if (request.asset.isEmpty() || !QFileInfo(request.asset).isFile()) {
    emit failed(title, request.asset.isEmpty() ? tr("Choose a rigged asset file.")
                                               : tr("%1: no such file").arg(request.asset));
    return false;
  }
  if (request.bundle.isEmpty()) {
    emit failed(title, tr("%1: choose where the new bundle goes.").arg(request.asset));
    return false;
  }
  if (!job_->start(request)) return false;
  heading_->setText(tr("Building <b>%1</b> from <b>%2</b> (%3 poses, %4, latent %5, %6 epochs)")
                        .arg(QFileInfo(request.bundle).fileName().toHtmlEscaped(),
                             QFileInfo(request.asset).fileName().toHtmlEscaped())
                        .arg(request.options.poses)
                        .arg(QString::fromStdString(request.options.training.network.model).toUpper())
                        .arg(request.options.training.network.latent)
                        .arg(request.options.training.epochs));
  elapsed_ = std::make_unique<QElapsedTimer>();
  elapsed_->start();
  cancel_->setEnabled(true);
  cancel_->setText(tr("Cancel"));
  showJobState();
  showLossCurve();
  pages_->setCurrentIndex(1);
  return true;
}

void NewCharacterModelDialog::cancelBuild() {
  if (!job_->running()) return;
  job_->cancel();
  cancel_->setEnabled(false);
  cancel_->setText(tr("Cancelling…"));
}

void NewCharacterModelDialog::reject() {
  if (job_->running()) {
    cancelBuild();  // the dialog stays until the engine has stopped
    return;
  }
  QDialog::reject();
}

bool NewCharacterModelDialog::showsProgress() const { return pages_->currentIndex() == 1; }

QString NewCharacterModelDialog::stageText() const { return stage_->text(); }

void NewCharacterModelDialog::browseAsset() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Rigged character"), QFileInfo(asset_->text()).absolutePath(),
                                                    tr(kAssetFilter));
  if (!path.isEmpty()) asset_->setText(path);
}

void NewCharacterModelDialog::browseBundle() {
  const QString path = QFileDialog::getSaveFileName(this, tr("New model bundle"), bundle_->text(), tr("Model bundles (*.demea)"));
  if (path.isEmpty()) return;
  bundle_->setText(path);
  bundle_edited_ = true;
}

void NewCharacterModelDialog::assetChanged(const QString& asset) {
  if (!bundle_edited_) bundle_->setText(asset.trimmed().isEmpty() ? QString() : default_bundle_path(asset.trimmed()));
}

void NewCharacterModelDialog::showJobState() {
  const CharacterBuildJob::State state = job_->state();
  const int current = state.started ? static_cast<int>(state.stage) : -1;
  for (int i = 0; i < kStageCount; ++i) {
    const QString name = QString::fromLatin1(stage_name(kStages[i]));
    const QString mark = i < current ? QString::fromUtf8("\u2714 ") : i == current ? QString::fromUtf8("\u25B6 ") : QString::fromUtf8("\u25CB ");
    stage_marks_[i]->setText(i == current ? "<b>" + mark + name + "</b>" : mark + name);
    stage_marks_[i]->setEnabled(i <= current);
  }
  stage_->setText(state.started ? tr("Stage %1 of %2: %3").arg(current + 1).arg(kStageCount).arg(stage_title(state.stage))
                                : tr("Starting…"));
  if (state.total > 0) {
    bar_->setRange(0, 1000);
    bar_->setValue(static_cast<int>(1000 * std::min(state.done, state.total) / state.total));
    bar_->setFormat(QString("%p%  (%1 / %2)").arg(state.done).arg(state.total));
  } else {
    bar_->setRange(0, 0);  // size unknown: busy
  }
  QString status = state.status;
  if (elapsed_) status += (status.isEmpty() ? "" : "  ·  ") + tr("elapsed %1").arg(elapsed_text(elapsed_->elapsed()));
  status_->setText(status);
}

void NewCharacterModelDialog::showLossCurve() {
  const CharacterOptions& options = job_->request().options;
  loss_chart_->setCurve(job_->lossCurve(), options.training.epochs, QString::fromStdString(options.units));
}

void NewCharacterModelDialog::showForm(const QString& note) {
  form_note_->setText(note);
  pages_->setCurrentIndex(0);
  elapsed_.reset();
}

}  // namespace demea::studio
