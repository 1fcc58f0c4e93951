#include "panels/latent_panel.hpp"

#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QScrollArea>
#include <QSignalBlocker>
#include <QSlider>
#include <QToolButton>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "studio_icons.hpp"

namespace demea::studio {

namespace {
constexpr int kSliderSteps = 1000;
}

LatentPanel::LatentPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  auto* buttons = new QGridLayout;
  auto* reset = new QPushButton(studio_icon(StudioIcon::Reset), tr("Reset all"), this);
  reset->setObjectName("resetAll");
  connect(reset, &QPushButton::clicked, this, &LatentPanel::resetAll);
  auto* random = new QPushButton(studio_icon(StudioIcon::Random), tr("Random sample"), this);
  random->setObjectName("randomSample");
  connect(random, &QPushButton::clicked, this, &LatentPanel::randomSample);
  auto* encode_file = new QPushButton(tr("Encode mesh file…"), this);
  connect(encode_file, &QPushButton::clicked, this, &LatentPanel::encodeFileRequested);
  auto* encode_sample = new QPushButton(tr("Encode test sample…"), this);
  connect(encode_sample, &QPushButton::clicked, this, &LatentPanel::encodeSampleRequested);
  buttons->addWidget(reset, 0, 0);
  buttons->addWidget(random, 0, 1);
  buttons->addWidget(encode_file, 1, 0);
  buttons->addWidget(encode_sample, 1, 1);
  layout->addLayout(buttons);

  auto* scroll = new QScrollArea(this);
  scroll->setWidgetResizable(true);
  rows_ = new QWidget(scroll);
  rows_layout_ = new QVBoxLayout(rows_);
  rows_layout_->setSpacing(2);
  scroll->setWidget(rows_);
  layout->addWidget(scroll, 1);
}

void LatentPanel::setStats(const LatentStats& stats) {
  stats_ = stats;
  const size_t n = stats.mean.size();
  while (QLayoutItem* item = rows_layout_->takeAt(0)) {  // the rows and the stretch below them
    delete item->widget();
    delete item;
  }
  sliders_.clear();
  fields_.clear();
  values_ = stats.mean;
  ranges_.assign(n, {-1.0, 1.0});
  for (size_t d = 0; d < n; ++d) {
    const double sd = d < stats.std.size() && stats.std[d] > 0 ? stats.std[d] : 1.0;
    ranges_[d] = {stats.mean[d] - 3 * sd, stats.mean[d] + 3 * sd};
    auto* row = new QWidget(rows_);
    auto* h = new QHBoxLayout(row);
    h->setContentsMargins(0, 0, 0, 0);
    auto* label = new QLabel(QString("z%1").arg(d), row);
    label->setMinimumWidth(28);
    auto* slider = new QSlider(Qt::Horizontal, row);
    slider->setObjectName(QString("latentSlider%1").arg(d));
    slider->setRange(0, kSliderSteps);
    auto* field = new QDoubleSpinBox(row);
    field->setDecimals(3);
    field->setRange(-1e6, 1e6);
    field->setSingleStep(sd / 10);
    field->setKeyboardTracking(false);
    auto* reset = new QToolButton(row);
    reset->setIcon(studio_icon(StudioIcon::Reset));
    reset->setToolTip(tr("Reset z%1 to the training mean").arg(d));
    h->addWidget(label);
    h->addWidget(slider, 1);
    h->addWidget(field);
    h->addWidget(reset);
    rows_layout_->addWidget(row);
    sliders_.push_back(slider);
    fields_.push_back(field);
    const int dim = static_cast<int>(d);
    connect(slider, &QSlider::valueChanged, this, [this, dim](int position) {
      if (!updating_) setValue(dim, static_cast<float>(sliderValue(dim, position)));
    });
    connect(slider, &QSlider::sliderPressed, this, &LatentPanel::sliderGestureStarted);
    connect(slider, &QSlider::sliderReleased, this, &LatentPanel::sliderGestureFinished);
    connect(field, &QDoubleSpinBox::valueChanged, this, [this, dim](double value) {
      if (!updating_) setValue(dim, static_cast<float>(value));
    });
    connect(reset, &QToolButton::clicked, this, [this, dim] { resetDim(dim); });
    showValue(dim);
  }
  rows_layout_->addStretch();
  // Lay the rows out now: otherwise the first frame after opening a model squeezes 32 rows into
  // the height of the old ones until the scroll area's next layout pass.
  rows_layout_->activate();
  rows_->adjustSize();
}

int LatentPanel::sliderPosition(int dim, double value) const {
  const auto [low, high] = ranges_[static_cast<size_t>(dim)];
  return static_cast<int>(std::lround((value - low) / (high - low) * kSliderSteps));
}

double LatentPanel::sliderValue(int dim, int position) const {
  const auto [low, high] = ranges_[static_cast<size_t>(dim)];
  return low + (high - low) * position / kSliderSteps;
}

void LatentPanel::showValue(int dim) {
  const size_t d = static_cast<size_t>(dim);
  auto& [low, high] = ranges_[d];
  const double value = values_[d];
  if (value < low) low = value;
  if (value > high) high = value;
  updating_ = true;
  sliders_[d]->setValue(sliderPosition(dim, value));
  fields_[d]->setValue(value);
  updating_ = false;
}

void LatentPanel::setValue(int dim, float value) {
  if (dim < 0 || dim >= size() || !std::isfinite(value)) return;
  values_[static_cast<size_t>(dim)] = value;
  showValue(dim);
  emit latentChanged(values_);
}

void LatentPanel::setLatent(const std::vector<float>& z) {
  if (static_cast<int>(z.size()) != size()) return;
  values_ = z;
  for (int d = 0; d < size(); ++d) showValue(d);
  emit latentChanged(values_);
}

void LatentPanel::resetAll() { setLatent(stats_.mean); }

void LatentPanel::resetDim(int dim) { setValue(dim, stats_.mean[static_cast<size_t>(dim)]); }

void LatentPanel::randomSample() {
  std::vector<float> z(values_.size());
  for (size_t d = 0; d < z.size(); ++d) {
    const double sd = d < stats_.std.size() ? stats_.std[d] : 1.0;
    std::normal_distribution<double> normal(stats_.mean[d], sd > 0 ? sd : 1.0);
    z[d] = static_cast<float>(normal(rng_));
  }
  setLatent(z);
}

}  // namespace demea::studio
