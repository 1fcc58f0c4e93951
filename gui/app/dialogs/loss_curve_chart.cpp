#include "dialogs/loss_curve_chart.hpp"

#include <QChart>
#include <QLegend>
#include <QLineSeries>
#include <QValueAxis>
#include <algorithm>
#include <cmath>

namespace demea::studio {

namespace {

QValueAxis* make_axis(const QString& title, const char* format) {
  auto* axis = new QValueAxis;
  axis->setTitleText(title);
  axis->setLabelFormat(format);
  return axis;
}

QLineSeries* make_series(const QString& name, const QColor& color, Qt::PenStyle style) {
  auto* series = new QLineSeries;
  series->setName(name);
  series->setPen(QPen(color, 2, style));
  series->setPointsVisible(true);
  return series;
}

}  // namespace

LossCurveChart::LossCurveChart(QWidget* parent) : QChartView(parent) {
  // The view's own default chart: setChart() would release it unowned (LeakSanitizer's 30 KB).
  QChart* chart = this->chart();
  chart->setTitle(tr("Training curve (after every epoch)"));
  chart->legend()->setAlignment(Qt::AlignBottom);
  chart->setMargins(QMargins(4, 4, 4, 4));
  train_loss_ = make_series(tr("training loss"), QColor(31, 119, 180), Qt::SolidLine);
  val_error_ = make_series(tr("validation error"), QColor(255, 127, 14), Qt::DashLine);
  epoch_axis_ = make_axis(tr("epoch"), "%d");
  epoch_axis_->setTickType(QValueAxis::TicksDynamic);
  epoch_axis_->setTickAnchor(0);
  loss_axis_ = make_axis(tr("training loss"), "%.3g");
  error_axis_ = make_axis(tr("validation error"), "%.3g");
  chart->addSeries(train_loss_);
  chart->addSeries(val_error_);
  chart->addAxis(epoch_axis_, Qt::AlignBottom);
  chart->addAxis(loss_axis_, Qt::AlignLeft);
  chart->addAxis(error_axis_, Qt::AlignRight);
  train_loss_->attachAxis(epoch_axis_);
  train_loss_->attachAxis(loss_axis_);
  val_error_->attachAxis(epoch_axis_);
  val_error_->attachAxis(error_axis_);
  setRenderHint(QPainter::Antialiasing);
  setCurve({}, 1, "m");
}

void LossCurveChart::setCurve(const std::vector<LossCurvePoint>& curve, int planned_epochs, const QString& units) {
  QList<QPointF> loss, error;
  double max_loss = 0, max_error = 0;
  int last_epoch = std::max(1, planned_epochs);
  for (const LossCurvePoint& point : curve) {
    loss.append(QPointF(point.epoch, point.train_loss));
    error.append(QPointF(point.epoch, point.val_error));
    max_loss = std::max(max_loss, point.train_loss);
    max_error = std::max(max_error, point.val_error);
    last_epoch = std::max(last_epoch, point.epoch);
  }
  train_loss_->replace(loss);
  val_error_->replace(error);
  epoch_axis_->setRange(0.5, last_epoch + 0.5);
  epoch_axis_->setTickInterval(std::max(1.0, std::round(last_epoch / 10.0)));
  loss_axis_->setRange(0, max_loss > 0 ? max_loss * 1.1 : 1.0);
  error_axis_->setRange(0, max_error > 0 ? max_error * 1.1 : 1.0);
  error_axis_->setTitleText(tr("validation error [%1]").arg(units));
}

int LossCurveChart::pointCount() const { return static_cast<int>(train_loss_->count()); }

}  // namespace demea::studio
