#pragma once
// HeatmapPanel: per-vertex Euclidean error of the shown mesh against a ground-truth mesh of the
// same topology, coloured on a MeshView with a scalar bar in the data's units, plus a histogram,
// a statistics line and a hover/click readout.
#include <QWidget>
#include <optional>

#include "views/color_maps.hpp"
#include "demea/geometry/metrics.hpp"

class QChartView;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QCheckBox;

namespace demea::studio {

class MeshView;

enum class RangeMode { Auto, Fixed, Shared };
// What the heatmap shows per vertex against the ground truth (demea/geometry/metrics.hpp): the distance,
// the largest relative length change of its edges, the largest normal angle of its faces.
enum class HeatmapMeasure { Error, EdgeDistortion, NormalDeviation };

class HeatmapPanel : public QWidget {
  Q_OBJECT
 public:
  explicit HeatmapPanel(MeshView* view, QWidget* parent = nullptr);

  void setUnits(const QString& units);
  // Throws demea::Error when the reference does not share the shown mesh's topology.
  void setReference(const TriMesh& reference, const QString& name);
  void clearReference();
  bool hasReference() const { return reference_.has_value(); }
  const TriMesh* reference() const { return reference_ ? &*reference_ : nullptr; }
  // Recomputes the errors for the view's current positions and recolours it.
  void refresh();
  void setMeasure(HeatmapMeasure measure);
  HeatmapMeasure measure() const;
  // The range used when the range mode is Shared (e.g. the comparison grid's common maximum).
  void setSharedRange(double high);

  const Eigen::VectorXd& errors() const { return errors_; }
  const ErrorStats& stats() const { return stats_; }
  double rangeHigh() const { return range_high_; }
  QString statisticsLine() const;

 signals:
  void loadReferenceRequested();
  void statisticsChanged(const QString& line);

 public slots:
  void showVertex(int vertex);

 private:
  void updateHistogram();
  ColorMap colorMap() const;
  RangeMode rangeMode() const;
  QString measureUnit() const;

  MeshView* view_;
  std::optional<TriMesh> reference_;
  QString reference_name_, units_ = "m";
  Eigen::VectorXd errors_;
  ErrorStats stats_;
  double range_high_ = 0, shared_high_ = 0;
  QLabel *reference_label_, *stats_label_, *readout_label_;
  QComboBox *measure_box_, *color_map_box_, *range_box_;
  QDoubleSpinBox* fixed_high_;
  QCheckBox* enabled_;
  QChartView* histogram_;
};

}  // namespace demea::studio
