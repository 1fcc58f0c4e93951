#pragma once
// File > New model from character…: a form for the asset, the output bundle and the training
// options, then the build's progress (stage, progress bar, loss curve, Cancel). The work itself is
// the engine's demea::build_character_model, run by a CharacterBuildJob.
#include <QDialog>

#include "workers/character_build_job.hpp"

class QCheckBox;
class QComboBox;
class QElapsedTimer;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QStackedWidget;

namespace demea::studio {

class LossCurveChart;

class NewCharacterModelDialog : public QDialog {
  Q_OBJECT
 public:
  explicit NewCharacterModelDialog(QWidget* parent = nullptr);
  ~NewCharacterModelDialog() override;

  // The form's contents as a request, and back.
  CharacterBuildRequest request() const;
  void setRequest(const CharacterBuildRequest& request);
  // Checks the form and starts the build; false (with failed()) when the form is not complete.
  bool startBuild();
  void cancelBuild();

  CharacterBuildJob* job() const { return job_; }
  LossCurveChart* lossChart() const { return loss_chart_; }
  bool showsProgress() const;
  // The stage line of the progress page, as shown ("Stage 4 of 4: training").
  QString stageText() const;

  // Assets Assimp reads that can carry a skin.
  static const char* const kAssetFilter;

 signals:
  // The bundle is written and complete.
  void modelBuilt(const QString& bundle, const QString& summary);
  void failed(const QString& title, const QString& message);

 protected:
  void reject() override;  // Esc or the window's close button cancel a running build first

 private:
  QWidget* buildFormPage();
  QWidget* buildProgressPage();
  void browseAsset();
  void browseBundle();
  void assetChanged(const QString& asset);
  void showJobState();
  void showLossCurve();
  void showForm(const QString& note);

  CharacterBuildJob* job_ = nullptr;
  QStackedWidget* pages_ = nullptr;
  // form
  QLineEdit *asset_ = nullptr, *bundle_ = nullptr;
  QSpinBox *poses_ = nullptr, *epochs_ = nullptr;
  QComboBox *latent_ = nullptr, *model_ = nullptr, *units_ = nullptr;
  QCheckBox* resume_ = nullptr;
  QLabel* form_note_ = nullptr;
  QPushButton* build_ = nullptr;
  bool bundle_edited_ = false;  // the user chose the output: it no longer follows the asset
  // progress
  QLabel *heading_ = nullptr, *stage_ = nullptr, *status_ = nullptr;
  QLabel* stage_marks_[4] = {};
  QProgressBar* bar_ = nullptr;
  LossCurveChart* loss_chart_ = nullptr;
  QPushButton* cancel_ = nullptr;
  std::unique_ptr<QElapsedTimer> elapsed_;
};

}  // namespace demea::studio
