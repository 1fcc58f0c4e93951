#pragma once
// LatentPanel: one slider and one numeric field per latent dimension. Slider ranges are
// mean ± 3 std from the bundle's training statistics, widened when a value falls outside.
#include <QWidget>
#include <random>
#include <vector>

#include "demea/nn/model.hpp"

class QDoubleSpinBox;
class QSlider;
class QVBoxLayout;

namespace demea::studio {

class LatentPanel : public QWidget {
  Q_OBJECT
 public:
  explicit LatentPanel(QWidget* parent = nullptr);

  void setStats(const LatentStats& stats);  // rebuilds the rows; values start at the mean
  int size() const { return static_cast<int>(values_.size()); }
  const std::vector<float>& latent() const { return values_; }
  // Sets all values (widening ranges as needed) and emits latentChanged once.
  void setLatent(const std::vector<float>& z);
  void setValue(int dim, float value);  // one dimension, emits latentChanged
  std::pair<double, double> range(int dim) const { return ranges_[static_cast<size_t>(dim)]; }
  QSlider* slider(int dim) const { return sliders_[static_cast<size_t>(dim)]; }

 signals:
  void latentChanged(const std::vector<float>& z);
  // A slider is pressed / released: the changes in between form one gesture (one undo step).
  void sliderGestureStarted();
  void sliderGestureFinished();
  void encodeFileRequested();
  void encodeSampleRequested();

 public slots:
  void resetAll();
  void resetDim(int dim);
  // Draws each dimension from N(mean, std) of the training latents.
  void randomSample();

 private:
  void showValue(int dim);
  int sliderPosition(int dim, double value) const;
  double sliderValue(int dim, int position) const;

  LatentStats stats_;
  std::vector<float> values_;
  std::vector<std::pair<double, double>> ranges_;
  std::vector<QSlider*> sliders_;
  std::vector<QDoubleSpinBox*> fields_;
  QWidget* rows_ = nullptr;
  QVBoxLayout* rows_layout_ = nullptr;
  std::mt19937 rng_{20200823u};  // fixed seed: the same clicks give the same samples
  bool updating_ = false;
};

}  // namespace demea::studio
