#include "panels/solver_panel.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QVBoxLayout>

namespace demea::studio {

SolverPanel::SolverPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  auto* form = new QFormLayout;
  kind_ = new QComboBox(this);
  kind_->setObjectName("solverKind");
  kind_->addItem(tr("Learned (latent, stays plausible)"), static_cast<int>(edit::SolverKind::Learned));
  kind_->addItem(tr("Free ED (meets handles exactly)"), static_cast<int>(edit::SolverKind::FreeED));
  kind_->addItem(tr("Hybrid (learned, then free ED)"), static_cast<int>(edit::SolverKind::Hybrid));
  form->addRow(tr("Solver"), kind_);
  prior_ = new QDoubleSpinBox(this);
  prior_->setObjectName("priorWeight");
  prior_->setRange(0.0, 1000.0);
  prior_->setDecimals(3);
  prior_->setSingleStep(0.1);
  prior_->setKeyboardTracking(false);
  prior_->setValue(edit::kDefaultPriorWeight);
  prior_->setToolTip(tr("How strongly the learned solve keeps the latent near the training distribution"));
  form->addRow(tr("Prior weight"), prior_);
  mirror_ = new QComboBox(this);
  mirror_->setObjectName("mirrorPlane");
  mirror_->addItem(tr("Off"), -1);
  mirror_->addItem(tr("Detect the plane"), static_cast<int>(edit::MirrorChoice::Detect));
  mirror_->addItem(tr("X plane (YZ)"), static_cast<int>(edit::MirrorChoice::X));
  mirror_->addItem(tr("Y plane (XZ)"), static_cast<int>(edit::MirrorChoice::Y));
  mirror_->addItem(tr("Z plane (XY)"), static_cast<int>(edit::MirrorChoice::Z));
  mirror_->setToolTip(tr("Mirror every drag and pin to the counterpart node across the template's mirror plane"));
  form->addRow(tr("Symmetry"), mirror_);
  mirror_status_ = new QLabel(this);
  mirror_status_->setObjectName("mirrorStatus");
  mirror_status_->setWordWrap(true);
  form->addRow(QString(), mirror_status_);
  layout->addLayout(form);

  auto* buttons = new QGridLayout;
  auto add_button = [&](const QString& name, const QString& text, const QString& tip, int row, int column) {
    auto* button = new QPushButton(text, this);
    button->setObjectName(name);
    button->setToolTip(tip);
    buttons->addWidget(button, row, column);
    return button;
  };
  connect(add_button("pinSelected", tr("Pin selected"), tr("Selected nodes hold their current positions (P)"), 0, 0),
          &QPushButton::clicked, this, &SolverPanel::pinRequested);
  connect(add_button("unpinSelected", tr("Unpin selected"), tr("Selected nodes are free again (U)"), 0, 1),
          &QPushButton::clicked, this, &SolverPanel::unpinRequested);
  connect(add_button("clearHandles", tr("Clear handles"), tr("Forget the dragged targets; the pose stays"), 1, 0),
          &QPushButton::clicked, this, &SolverPanel::clearHandlesRequested);
  connect(add_button("reencode", tr("Re-encode"), tr("The latent nearest the edited mesh, to go on with the sliders"), 1, 1),
          &QPushButton::clicked, this, &SolverPanel::reencodeRequested);
  cancel_ = add_button("cancelSolve", tr("Cancel solve"), tr("Stop the solve in flight (Esc)"), 2, 0);
  cancel_->setEnabled(false);
  connect(cancel_, &QPushButton::clicked, this, &SolverPanel::cancelRequested);
  layout->addLayout(buttons);

  report_ = new QLabel(tr("Turn on View ▸ Drag ED nodes (H), click a node, drag it."), this);
  report_->setObjectName("solveReport");
  report_->setWordWrap(true);
  layout->addWidget(report_);
  layout->addStretch();

  auto emit_settings = [this] {
    prior_->setEnabled(settings().kind != edit::SolverKind::FreeED);
    emit settingsEdited(settings());
  };
  connect(kind_, &QComboBox::currentIndexChanged, this, emit_settings);
  connect(prior_, &QDoubleSpinBox::valueChanged, this, emit_settings);
  connect(mirror_, &QComboBox::currentIndexChanged, this, emit_settings);
}

SolverSettings SolverPanel::settings() const {
  SolverSettings settings;
  settings.kind = static_cast<edit::SolverKind>(kind_->currentData().toInt());
  settings.prior_weight = prior_->value();
  const int mirror = mirror_->currentData().toInt();
  if (mirror >= 0) settings.mirror = static_cast<edit::MirrorChoice>(mirror);
  return settings;
}

void SolverPanel::setSettings(const SolverSettings& settings) {
  const QSignalBlocker block_kind(kind_), block_prior(prior_), block_mirror(mirror_);
  mirror_->setCurrentIndex(mirror_->findData(settings.mirror ? static_cast<int>(*settings.mirror) : -1));
  kind_->setCurrentIndex(kind_->findData(static_cast<int>(settings.kind)));
  prior_->setValue(settings.prior_weight);
  prior_->setEnabled(settings.kind != edit::SolverKind::FreeED);
}

void SolverPanel::setReport(const QString& text) { report_->setText(text); }

QString SolverPanel::report() const { return report_->text(); }

void SolverPanel::setSolving(bool solving) { cancel_->setEnabled(solving); }

void SolverPanel::setMirrorStatus(const QString& text) { mirror_status_->setText(text); }

QString SolverPanel::mirrorStatus() const { return mirror_status_->text(); }

}  // namespace demea::studio
