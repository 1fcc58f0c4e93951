#pragma once
// File ▸ Export mesh / Export animation: the format (every registered writer), the file or folder,
// the up axis and units (each "as the format expects" by default), and for animations the frame
// rate, the glTF encoding and its morph-target limit. The dialog only collects choices; MainWindow runs the export.
#include <QDialog>

#include "export_choices.hpp"

class QComboBox;
class QDoubleSpinBox;
class QLineEdit;
class QSpinBox;

namespace demea::studio {

class ExportDialog : public QDialog {
  Q_OBJECT
 public:
  ExportDialog(ExportKind kind, const QString& suggested_stem, QWidget* parent = nullptr);

  ExportFormat format() const;
  QString path() const;  // with the format's extension
  ExportChoices choices() const;

  // For tests and scripted use: pick a format by extension ("" = folder), set the path.
  bool selectFormat(const QString& extension);
  void setPath(const QString& path);
  void setUpAxis(std::optional<UpAxis> up);
  void setUnits(std::optional<std::string> units);
  void setMaxMorphTargets(int targets);  // animations only

 private:
  void browse();
  void formatChanged();

  ExportKind kind_;
  std::vector<ExportFormat> formats_;
  QComboBox* format_ = nullptr;
  QLineEdit* path_ = nullptr;
  QComboBox* up_ = nullptr;
  QComboBox* units_ = nullptr;
  QDoubleSpinBox* fps_ = nullptr;
  QComboBox* encoding_ = nullptr;
  QSpinBox* max_targets_ = nullptr;
  QString stem_;
};

}  // namespace demea::studio
