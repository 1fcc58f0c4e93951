#pragma once
// The training's loss curve while a model trains: the mean training loss and the validation error
// after every finished epoch, over the planned epochs.
#include <QChartView>
#include <vector>

#include "workers/character_build_job.hpp"

class QLineSeries;
class QValueAxis;

namespace demea::studio {

class LossCurveChart : public QChartView {
  Q_OBJECT
 public:
  explicit LossCurveChart(QWidget* parent = nullptr);
  // Shows `curve` on an epoch axis from 1 to `planned_epochs` (or the curve's last epoch);
  // `units` labels the validation error.
  void setCurve(const std::vector<LossCurvePoint>& curve, int planned_epochs, const QString& units);
  int pointCount() const;

 private:
  QLineSeries *train_loss_ = nullptr, *val_error_ = nullptr;
  QValueAxis *epoch_axis_ = nullptr, *loss_axis_ = nullptr, *error_axis_ = nullptr;
};

}  // namespace demea::studio
