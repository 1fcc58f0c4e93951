#include "panels/heatmap_panel.hpp"

#include <QAreaSeries>
#include <QLineSeries>
#include <QLinearGradient>
#include <QChart>
#include <QChartView>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QPushButton>
#include <QValueAxis>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "demea/core/error.hpp"
#include "demea/core/evaluation.hpp"
#include "views/mesh_view.hpp"
#include "studio_icons.hpp"

namespace demea::studio {

HeatmapPanel::HeatmapPanel(MeshView* view, QWidget* parent) : QWidget(parent), view_(view) {
  auto* layout = new QVBoxLayout(this);
  auto* load = new QPushButton(studio_icon(StudioIcon::Heatmap), tr("Load ground truth…"), this);
  load->setObjectName("loadReference");
  connect(load, &QPushButton::clicked, this, &HeatmapPanel::loadReferenceRequested);
  layout->addWidget(load);
  reference_label_ = new QLabel(tr("No ground truth loaded."), this);
  reference_label_->setWordWrap(true);
  layout->addWidget(reference_label_);

  auto* form = new QFormLayout;
  enabled_ = new QCheckBox(tr("Show heatmap"), this);
  enabled_->setChecked(true);
  connect(enabled_, &QCheckBox::toggled, this, &HeatmapPanel::refresh);
  form->addRow(enabled_);
  measure_box_ = new QComboBox(this);
  measure_box_->setObjectName("measure");
  measure_box_->addItems({tr("Error"), tr("Edge distortion"), tr("Normal deviation")});
  measure_box_->setToolTip(tr("Distance to the ground truth, or the local artifacts: the largest relative "
                              "length change of a vertex's edges, the largest angle of its faces' normals"));
  connect(measure_box_, &QComboBox::currentIndexChanged, this, &HeatmapPanel::refresh);
  form->addRow(tr("Measure"), measure_box_);
  color_map_box_ = new QComboBox(this);
  color_map_box_->setObjectName("colorMap");
  color_map_box_->addItems(color_map_names());
  connect(color_map_box_, &QComboBox::currentIndexChanged, this, &HeatmapPanel::refresh);
  form->addRow(tr("Colour map"), color_map_box_);
  range_box_ = new QComboBox(this);
  range_box_->setObjectName("rangeMode");
  range_box_->addItems({tr("Auto (0 … max)"), tr("Fixed"), tr("Shared")});
  connect(range_box_, &QComboBox::currentIndexChanged, this, &HeatmapPanel::refresh);
  form->addRow(tr("Range"), range_box_);
  fixed_high_ = new QDoubleSpinBox(this);
  fixed_high_->setObjectName("fixedHigh");
  fixed_high_->setDecimals(5);
  fixed_high_->setRange(1e-6, 1e6);
  fixed_high_->setValue(0.01);
  connect(fixed_high_, &QDoubleSpinBox::valueChanged, this, &HeatmapPanel::refresh);
  form->addRow(tr("Fixed maximum"), fixed_high_);
  layout->addLayout(form);

  stats_label_ = new QLabel(this);
  stats_label_->setObjectName("statistics");
  stats_label_->setWordWrap(true);
  stats_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(stats_label_);
  readout_label_ = new QLabel(tr("Hover over the mesh for a vertex readout."), this);
  readout_label_->setObjectName("readout");
  layout->addWidget(readout_label_);

  histogram_ = new QChartView(this);
  histogram_->setMinimumHeight(170);
  histogram_->setRenderHint(QPainter::Antialiasing);
  layout->addWidget(histogram_, 1);
  layout->addStretch();
}

void HeatmapPanel::setUnits(const QString& units) {
  units_ = units.isEmpty() ? QString("m") : units;
  refresh();
}

ColorMap HeatmapPanel::colorMap() const { return color_map_from_index(color_map_box_->currentIndex()); }
RangeMode HeatmapPanel::rangeMode() const { return static_cast<RangeMode>(range_box_->currentIndex()); }

void HeatmapPanel::setReference(const TriMesh& reference, const QString& name) {
  if (!view_->hasMesh()) throw Error(name.toStdString(), "open a mesh or a model before loading a ground truth");
  if (reference.num_vertices() != view_->vertexCount())
    throw Error(name.toStdString(), "has " + std::to_string(reference.num_vertices()) +
                                        " vertices, the shown mesh has " +
                                        std::to_string(view_->vertexCount()) +
                                        "; a heatmap needs the same topology");
  reference_ = reference;
  reference_name_ = name;
  reference_label_->setText(tr("Ground truth: %1 (%2 vertices)").arg(name).arg(reference.num_vertices()));
  refresh();
}

void HeatmapPanel::clearReference() {
  reference_.reset();
  errors_.resize(0);
  stats_ = {};
  reference_label_->setText(tr("No ground truth loaded."));
  stats_label_->clear();
  view_->clearScalars();
  updateHistogram();
}

void HeatmapPanel::setSharedRange(double high) {
  shared_high_ = high;
  if (rangeMode() == RangeMode::Shared) refresh();
}

void HeatmapPanel::setMeasure(HeatmapMeasure measure) { measure_box_->setCurrentIndex(static_cast<int>(measure)); }

HeatmapMeasure HeatmapPanel::measure() const { return static_cast<HeatmapMeasure>(measure_box_->currentIndex()); }

QString HeatmapPanel::measureUnit() const {
  switch (measure()) {
    case HeatmapMeasure::EdgeDistortion: return tr("ratio");
    case HeatmapMeasure::NormalDeviation: return tr("deg");
    case HeatmapMeasure::Error: break;
  }
  return units_;
}

QString HeatmapPanel::statisticsLine() const {
  if (!stats_.count) return {};
  return tr("%6 %1 ± %2 %5, median %3, max %4 %5")
      .arg(stats_.mean, 0, 'g', 4).arg(stats_.std, 0, 'g', 3).arg(stats_.median, 0, 'g', 4)
      .arg(stats_.max, 0, 'g', 4).arg(measureUnit(), measure_box_->currentText().toLower());
}

void HeatmapPanel::refresh() {
  if (!reference_ || view_->vertexCount() != reference_->num_vertices()) {
    if (view_->hasScalars()) view_->clearScalars();
    return;
  }
  switch (measure()) {
    case HeatmapMeasure::Error: errors_ = per_vertex_error(view_->positions(), reference_->V); break;
    case HeatmapMeasure::EdgeDistortion:
      errors_ = vertex_edge_distortion(view_->positions(), reference_->V, reference_->F);
      break;
    case HeatmapMeasure::NormalDeviation:
      errors_ = vertex_normal_deviation(view_->positions(), reference_->V, reference_->F);
      break;
  }
  stats_ = summarize(std::vector<double>(errors_.data(), errors_.data() + errors_.size()));
  switch (rangeMode()) {
    case RangeMode::Auto: range_high_ = stats_.max; break;
    case RangeMode::Fixed: range_high_ = fixed_high_->value(); break;
    case RangeMode::Shared: range_high_ = shared_high_ > 0 ? shared_high_ : stats_.max; break;
  }
  if (!(range_high_ > 0)) range_high_ = 1e-9;
  fixed_high_->setEnabled(rangeMode() == RangeMode::Fixed);
  if (enabled_->isChecked())
    view_->setScalars(errors_, 0.0, range_high_, colorMap(),
                      tr("%1 [%2]").arg(measure_box_->currentText().toLower(), measureUnit()));
  else
    view_->clearScalars();
  stats_label_->setText(statisticsLine());
  updateHistogram();
  emit statisticsChanged(statisticsLine());
}

void HeatmapPanel::updateHistogram() {
  if (errors_.size() == 0 && histogram_->chart()->series().isEmpty()) return;
  // A fresh chart each time: re-using one left the removed axes' labels drawn over the new ones.
  auto* chart = new QChart;
  chart->legend()->hide();
  chart->setMargins(QMargins(2, 2, 2, 2));
  QChart* old = histogram_->chart();
  histogram_->setChart(chart);
  delete old;
  if (errors_.size() == 0) return;
  const int bins = 20;
  const std::vector<long long> counts = histogram_counts(errors_, 0.0, range_high_, bins);
  // One stepped area over a numeric error axis: the axis labels are real values that always fit,
  // and a gradient along x gives each bin its colour-map colour.
  auto* upper = new QLineSeries;
  long long highest = 1;
  for (int b = 0; b < bins; ++b) {
    const auto count = static_cast<double>(counts[static_cast<size_t>(b)]);
    upper->append(range_high_ * b / bins, count);
    upper->append(range_high_ * (b + 1) / bins, count);
    highest = std::max(highest, counts[static_cast<size_t>(b)]);
  }
  auto* area = new QAreaSeries(upper);
  upper->setParent(area);  // the area series does not own its boundary line (LeakSanitizer)
  QLinearGradient gradient(0.0, 0.5, 1.0, 0.5);
  gradient.setCoordinateMode(QGradient::ObjectBoundingMode);
  for (int k = 0; k <= 10; ++k) gradient.setColorAt(k / 10.0, color_map_sample(colorMap(), k / 10.0));
  area->setBrush(gradient);
  area->setPen(QPen(QColor(60, 60, 60), 1));
  chart->addSeries(area);
  auto* x_axis = new QValueAxis;
  x_axis->setRange(0, range_high_);
  x_axis->setTickCount(5);
  // Enough decimals for about three significant digits at the top of the range.
  const int decimals = std::clamp(2 - static_cast<int>(std::floor(std::log10(range_high_))), 0, 8);
  x_axis->setLabelFormat(QString("%.%1f").arg(decimals));
  x_axis->setTitleText(tr("error [%1]").arg(units_));
  auto* y_axis = new QValueAxis;
  y_axis->setRange(0, static_cast<double>(highest) * 1.05);
  y_axis->setLabelFormat("%d");
  y_axis->setTitleText(tr("vertices"));
  chart->addAxis(x_axis, Qt::AlignBottom);
  chart->addAxis(y_axis, Qt::AlignLeft);
  area->attachAxis(x_axis);
  area->attachAxis(y_axis);
}

void HeatmapPanel::showVertex(int vertex) {
  if (vertex < 0) {
    readout_label_->setText(tr("Hover over the mesh for a vertex readout."));
    return;
  }
  QString text = tr("vertex %1").arg(vertex);
  if (errors_.size() > vertex) text += tr(": error %1 %2").arg(errors_(vertex), 0, 'g', 4).arg(units_);
  readout_label_->setText(text);
}

}  // namespace demea::studio
