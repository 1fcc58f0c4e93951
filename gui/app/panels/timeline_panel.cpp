#include "panels/timeline_panel.hpp"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QVBoxLayout>
#include <cmath>

#include "sequence_export.hpp"
#include "studio_icons.hpp"

namespace demea::studio {

namespace {
constexpr int kScrubSteps = 1000;
}

TimelinePanel::TimelinePanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  list_ = new QListWidget(this);
  list_->setObjectName("keyframeList");
  layout->addWidget(list_, 1);
  auto* keys = new QHBoxLayout;
  key_time_ = new QDoubleSpinBox(this);
  key_time_->setObjectName("keyTime");
  key_time_->setRange(0.0, 3600.0);
  key_time_->setDecimals(2);
  key_time_->setSuffix(tr(" s"));
  auto* add = new QPushButton(tr("Add key"), this);
  add->setObjectName("addKey");
  add->setToolTip(tr("The current pose as a keyframe at this time"));
  auto* remove = new QPushButton(tr("Remove"), this);
  remove->setObjectName("removeKey");
  keys->addWidget(key_time_);
  keys->addWidget(add);
  keys->addWidget(remove);
  layout->addLayout(keys);
  auto* playback = new QHBoxLayout;
  play_ = new QPushButton(tr("Play"), this);
  play_->setObjectName("playKeys");
  scrub_ = new QSlider(Qt::Horizontal, this);
  scrub_->setObjectName("timelineScrub");
  scrub_->setRange(0, kScrubSteps);
  smooth_ = new QCheckBox(tr("Smooth"), this);
  smooth_->setObjectName("smoothKeys");
  smooth_->setToolTip(tr("Catmull-Rom through the keys instead of straight lines in the latent"));
  auto* export_button = new QPushButton(studio_icon(StudioIcon::Export), tr("Export"), this);
  export_button->setObjectName("exportKeys");
  playback->addWidget(play_);
  playback->addWidget(scrub_, 1);
  playback->addWidget(smooth_);
  playback->addWidget(export_button);
  layout->addLayout(playback);

  attach_sequence_export_menu(export_button, "keyframes", [this](const QString& target) { emit exportRequested(target); });
  connect(add, &QPushButton::clicked, this, [this] {
    emit addKeyRequested(key_time_->value());
    key_time_->setValue(key_time_->value() + 1.0);
  });
  connect(remove, &QPushButton::clicked, this, [this] {
    if (list_->currentRow() >= 0) emit removeKeyRequested(list_->currentRow());
  });
  connect(list_, &QListWidget::currentRowChanged, this, [this](int row) {
    if (row >= 0 && static_cast<size_t>(row) < keys_.size()) showTime(keys_[static_cast<size_t>(row)].time);
  });
  connect(scrub_, &QSlider::valueChanged, this, [this](int position) {
    if (keys_.empty()) return;
    playhead_ = keys_.front().time + duration() * position / kScrubSteps;
    emit timeChanged(playhead_);
  });
  connect(play_, &QPushButton::clicked, this, [this] { playing() ? stop() : play(); });
  timer_.setInterval(static_cast<int>(1000 / kFramesPerSecond));
  connect(&timer_, &QTimer::timeout, this, [this] {
    if (keys_.size() < 2) return stop();
    double next = playhead_ + 1.0 / kFramesPerSecond;
    if (next > keys_.back().time) next = keys_.front().time;  // loops
    showTime(next);
  });
}

void TimelinePanel::setKeyframes(const std::vector<Keyframe>& keys) {
  keys_ = keys;
  const QSignalBlocker block(list_);
  list_->clear();
  for (const Keyframe& key : keys_) list_->addItem(tr("%1 s").arg(key.time, 0, 'f', 2));
  if (!keys_.empty()) key_time_->setValue(keys_.back().time + 1.0);
}

double TimelinePanel::duration() const { return keys_.empty() ? 0.0 : keys_.back().time - keys_.front().time; }

double TimelinePanel::time() const { return playhead_; }

KeyInterpolation TimelinePanel::interpolation() const {
  return smooth_->isChecked() ? KeyInterpolation::Smooth : KeyInterpolation::Linear;
}

void TimelinePanel::showTime(double time) {
  if (keys_.empty()) return;
  playhead_ = time;
  const double span = duration();
  {
    const QSignalBlocker block(scrub_);
    scrub_->setValue(span > 0 ? static_cast<int>(std::lround((time - keys_.front().time) / span * kScrubSteps)) : 0);
  }
  emit timeChanged(time);
}

void TimelinePanel::play() {
  if (keys_.size() < 2) return;
  play_->setText(tr("Stop"));
  timer_.start();
}

void TimelinePanel::stop() {
  play_->setText(tr("Play"));
  timer_.stop();
}

}  // namespace demea::studio
