#include "dialogs/export_dialog.hpp"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>

namespace demea::studio {

ExportDialog::ExportDialog(ExportKind kind, const QString& suggested_stem, QWidget* parent)
    : QDialog(parent), kind_(kind), formats_(export_formats(kind)), stem_(suggested_stem) {
  setWindowTitle(kind == ExportKind::Mesh ? tr("Export mesh") : tr("Export animation"));
  auto* form = new QFormLayout(this);
  format_ = new QComboBox(this);
  for (const auto& f : formats_) format_->addItem(f.label, f.extension);
  form->addRow(tr("Format"), format_);
  auto* row = new QHBoxLayout;
  path_ = new QLineEdit(this);
  auto* browse_button = new QPushButton(tr("Browse…"), this);
  row->addWidget(path_, 1);
  row->addWidget(browse_button);
  form->addRow(tr("File"), row);
  up_ = new QComboBox(this);
  up_->addItem(tr("As the format expects"));
  up_->addItem(tr("Y up (glTF, FBX, Maya, Unity)"));
  up_->addItem(tr("Z up (Blender, 3ds Max, Unreal, printing)"));
  form->addRow(tr("Up axis"), up_);
  units_ = new QComboBox(this);
  units_->addItem(tr("As the format expects (glTF: metres, others: the model's units)"));
  units_->addItem(tr("Metres"), "m");
  units_->addItem(tr("Centimetres"), "cm");
  units_->addItem(tr("Millimetres"), "mm");
  form->addRow(tr("Units"), units_);
  if (kind == ExportKind::Animation) {
    fps_ = new QDoubleSpinBox(this);
    fps_->setRange(1, 240);
    fps_->setValue(30);
    form->addRow(tr("Frames per second"), fps_);
    encoding_ = new QComboBox(this);
    encoding_->addItem(tr("Morph targets up to the limit, then baked keyframes"));
    encoding_->addItem(tr("One morph target per frame"));
    encoding_->addItem(tr("Baked keyframes (the limit's number of targets)"));
    form->addRow(tr("glTF animation"), encoding_);
    max_targets_ = new QSpinBox(this);
    max_targets_->setObjectName("maxTargets");
    max_targets_->setRange(1, 4096);
    max_targets_->setValue(kDefaultMaxMorphTargets);
    max_targets_->setToolTip(tr("The most morph targets the client plays (many mobile viewers: 8 to 64)"));
    form->addRow(tr("Morph target limit"), max_targets_);
  }
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  buttons->button(QDialogButtonBox::Ok)->setText(tr("Export"));
  form->addRow(buttons);
  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  connect(browse_button, &QPushButton::clicked, this, &ExportDialog::browse);
  connect(format_, &QComboBox::currentIndexChanged, this, &ExportDialog::formatChanged);
  formatChanged();
}

ExportFormat ExportDialog::format() const {
  const int index = format_->currentIndex();
  return index >= 0 ? formats_[static_cast<size_t>(index)] : ExportFormat{};
}

QString ExportDialog::path() const { return with_extension(path_->text().trimmed(), format()); }

ExportChoices ExportDialog::choices() const {
  ExportChoices c;
  if (up_->currentIndex() == 1) c.up = UpAxis::Y;
  if (up_->currentIndex() == 2) c.up = UpAxis::Z;
  if (units_->currentIndex() > 0) c.units = units_->currentData().toString().toStdString();
  if (fps_ != nullptr) c.frames_per_second = fps_->value();
  if (encoding_ != nullptr) {
    const AnimationEncoding encodings[] = {AnimationEncoding::Auto, AnimationEncoding::MorphTargets,
                                           AnimationEncoding::BakedKeyframes};
    c.encoding = encodings[encoding_->currentIndex()];
    c.max_morph_targets = max_targets_->value();
  }
  return c;
}

bool ExportDialog::selectFormat(const QString& extension) {
  const int index = format_->findData(extension);
  if (index < 0) return false;
  format_->setCurrentIndex(index);
  return true;
}

void ExportDialog::setPath(const QString& path) { path_->setText(path); }

void ExportDialog::setUpAxis(std::optional<UpAxis> up) { up_->setCurrentIndex(!up ? 0 : *up == UpAxis::Y ? 1 : 2); }

void ExportDialog::setMaxMorphTargets(int targets) {
  if (max_targets_ != nullptr) max_targets_->setValue(targets);
}

void ExportDialog::setUnits(std::optional<std::string> units) {
  units_->setCurrentIndex(units ? std::max(0, units_->findData(QString::fromStdString(*units))) : 0);
}

void ExportDialog::browse() {
  const ExportFormat f = format();
  QString chosen;
  if (f.extension.isEmpty()) {
    chosen = QFileDialog::getExistingDirectory(this, tr("Folder for the OBJ frames"), path_->text());
  } else {
    const QString filter = QStringLiteral("%1 (*%2)").arg(f.label, f.extension);
    chosen = QFileDialog::getSaveFileName(this, windowTitle(), path(), filter);
  }
  if (!chosen.isEmpty()) path_->setText(with_extension(chosen, f));
}

void ExportDialog::formatChanged() {
  const ExportFormat f = format();
  if (encoding_ != nullptr) {
    encoding_->setEnabled(f.extension == ".glb" || f.extension == ".gltf");
    max_targets_->setEnabled(encoding_->isEnabled());
  }
  QFileInfo current(path_->text().trimmed());
  const QString base = path_->text().trimmed().isEmpty()
                           ? QDir(QDir::homePath()).filePath(stem_)
                           : current.dir().filePath(current.completeBaseName().isEmpty() ? stem_ : current.completeBaseName());
  path_->setText(f.extension.isEmpty() ? base : base + f.extension);
}

}  // namespace demea::studio
