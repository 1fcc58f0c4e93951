#pragma once
// TimelinePanel: the pose keyframes of the session (editing/keyframes), a time slider to scrub,
// playback, linear or smooth interpolation, and export of the clip through the sequence exporters
// (animated .glb with morph targets, or OBJ frames). It shows and asks; the window acts.
#include <QTimer>
#include <QWidget>

#include "editing/keyframes.hpp"

class QCheckBox;
class QDoubleSpinBox;
class QListWidget;
class QPushButton;
class QSlider;

namespace demea::studio {

class TimelinePanel : public QWidget {
  Q_OBJECT
 public:
  static constexpr double kFramesPerSecond = 30.0;
  explicit TimelinePanel(QWidget* parent = nullptr);

  void setKeyframes(const std::vector<Keyframe>& keys);  // shows them
  double time() const;
  KeyInterpolation interpolation() const;
  bool playing() const { return timer_.isActive(); }
  void play();
  void stop();

 signals:
  void addKeyRequested(double time);  // the current pose as a key at `time`
  void removeKeyRequested(int index);
  void timeChanged(double time);      // scrubbing or playback: show the pose at `time`
  void exportRequested(const QString& target);  // .glb path or folder

 private:
  void showTime(double time);
  double duration() const;

  std::vector<Keyframe> keys_;  // a copy for display; the session holds the keys
  QListWidget* list_ = nullptr;
  QDoubleSpinBox* key_time_ = nullptr;
  QSlider* scrub_ = nullptr;
  QCheckBox* smooth_ = nullptr;
  QPushButton* play_ = nullptr;
  QTimer timer_;
  double playhead_ = 0.0;
};

}  // namespace demea::studio
