#pragma once
// SolverPanel: the editing dock. Which solver moves the mesh when handles are dragged (learned,
// free ED, hybrid), the prior weight of the learned solve, symmetric editing (mirror plane), pin / unpin / clear / re-encode /
// cancel buttons, and a line reporting the last solve. It only shows and asks; EditController acts.
#include <QWidget>

#include "editing/edit_state.hpp"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;

namespace demea::studio {

class SolverPanel : public QWidget {
  Q_OBJECT
 public:
  explicit SolverPanel(QWidget* parent = nullptr);

  SolverSettings settings() const;
  void setSettings(const SolverSettings& settings);  // shows them without emitting
  void setReport(const QString& text);
  QString report() const;
  void setSolving(bool solving);  // enables Cancel
  // What the mirror choice found (the plane and its error, or that the template has none).
  void setMirrorStatus(const QString& text);
  QString mirrorStatus() const;

 signals:
  void settingsEdited(const demea::studio::SolverSettings& settings);
  void pinRequested();
  void unpinRequested();
  void clearHandlesRequested();
  void reencodeRequested();
  void cancelRequested();

 private:
  QComboBox* kind_ = nullptr;
  QDoubleSpinBox* prior_ = nullptr;
  QComboBox* mirror_ = nullptr;
  QLabel* mirror_status_ = nullptr;
  QLabel* report_ = nullptr;
  QPushButton* cancel_ = nullptr;
};

}  // namespace demea::studio
