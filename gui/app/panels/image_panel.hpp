#pragma once
// ImagePanel: the input of an image-to-mesh reconstruction (File ▸ Open image / Open image
// sequence): the depth map or RGB image, what it is and whether its ground truth is known, and for
// a sequence the frame slider, play/pause, the smoothing alpha (supplement S.1; 1: none) and the
// export menu of the sequence panels. It shows and asks; the window encodes, smooths and decodes.
#include <QImage>
#include <QTimer>
#include <QWidget>

class QLabel;
class QPushButton;
class QSlider;

namespace demea::studio {

class ImagePanel : public QWidget {
  Q_OBJECT
 public:
  static constexpr double kFramesPerSecond = 10.0;
  static constexpr int kAlphaSteps = 100;  // the alpha slider's positions: alpha = position / 100
  static constexpr double kMinAlpha = 0.05;
  explicit ImagePanel(QWidget* parent = nullptr);

  // No input: the hint instead of an image; the sequence controls hide.
  void clear(const QString& hint);
  void setImage(const QImage& image, const QString& caption);
  const QImage& image() const { return image_; }
  QString caption() const;
  // 1: a single image (the sequence controls hide); more: a sequence at frame 0.
  void setFrameCount(int frames);
  int frameCount() const { return frames_; }
  int frame() const;
  void setFrame(int frame);  // emits frameChanged when it changes
  double alpha() const;
  void setAlpha(double alpha);  // clamped to [kMinAlpha, 1]; emits alphaChanged when it changes
  bool playing() const { return timer_.isActive(); }
  void setPlaying(bool playing);
  QSlider* frameSlider() const { return frame_slider_; }
  QSlider* alphaSlider() const { return alpha_slider_; }

 signals:
  void frameChanged(int frame);
  void alphaChanged(double alpha);
  void exportRequested(const QString& target);  // the smoothed sequence: a file, or a folder for OBJ frames

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void showFrameLabel();

  QImage image_;
  int frames_ = 0;
  QWidget* picture_ = nullptr;
  QLabel *caption_ = nullptr, *frame_label_ = nullptr, *alpha_label_ = nullptr;
  QWidget* sequence_ = nullptr;
  QPushButton *play_ = nullptr, *export_ = nullptr;
  QSlider *frame_slider_ = nullptr, *alpha_slider_ = nullptr;
  QTimer timer_;
};

}  // namespace demea::studio
