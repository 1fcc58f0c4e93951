#include "panels/image_panel.hpp"

#include <QEvent>
#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QPushButton>
#include <QSlider>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "sequence_export.hpp"

namespace demea::studio {

ImagePanel::ImagePanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  picture_ = new QWidget(this);
  picture_->setObjectName("inputImage");
  picture_->setMinimumSize(160, 160);
  picture_->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
  picture_->installEventFilter(this);
  layout->addWidget(picture_, 1);
  caption_ = new QLabel(this);
  caption_->setObjectName("inputCaption");
  caption_->setWordWrap(true);
  caption_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(caption_);

  sequence_ = new QWidget(this);
  auto* controls = new QVBoxLayout(sequence_);
  controls->setContentsMargins(0, 0, 0, 0);
  auto* frame_row = new QHBoxLayout;
  play_ = new QPushButton(tr("Play"), sequence_);
  play_->setObjectName("playImageSequence");
  play_->setCheckable(true);
  frame_slider_ = new QSlider(Qt::Horizontal, sequence_);
  frame_slider_->setObjectName("imageFrame");
  frame_label_ = new QLabel(sequence_);
  frame_row->addWidget(play_);
  frame_row->addWidget(frame_slider_, 1);
  frame_row->addWidget(frame_label_);
  controls->addLayout(frame_row);
  auto* alpha_row = new QHBoxLayout;
  alpha_row->addWidget(new QLabel(tr("Smoothing α"), sequence_));
  alpha_slider_ = new QSlider(Qt::Horizontal, sequence_);
  alpha_slider_->setObjectName("smoothingAlpha");
  alpha_slider_->setRange(static_cast<int>(std::lround(kMinAlpha * kAlphaSteps)), kAlphaSteps);
  alpha_slider_->setValue(kAlphaSteps);
  alpha_slider_->setToolTip(tr("z'(t) = α enc(t) + (1 − α) z'(t − 1): 1 shows every frame as encoded, lower values smooth "
                               "the sequence more (and lag behind fast motion)"));
  alpha_label_ = new QLabel(sequence_);
  alpha_row->addWidget(alpha_slider_, 1);
  alpha_row->addWidget(alpha_label_);
  controls->addLayout(alpha_row);
  export_ = new QPushButton(tr("Export smoothed sequence"), sequence_);
  export_->setObjectName("exportImageSequence");
  attach_sequence_export_menu(export_, "track", [this](const QString& target) { emit exportRequested(target); });
  controls->addWidget(export_);
  layout->addWidget(sequence_);

  timer_.setInterval(static_cast<int>(1000.0 / kFramesPerSecond));
  connect(&timer_, &QTimer::timeout, this, [this] { setFrame(frames_ > 0 ? (frame() + 1) % frames_ : 0); });
  connect(play_, &QPushButton::toggled, this, &ImagePanel::setPlaying);
  connect(frame_slider_, &QSlider::valueChanged, this, [this](int value) {
    showFrameLabel();
    emit frameChanged(value);
  });
  connect(alpha_slider_, &QSlider::valueChanged, this, [this](int) {
    alpha_label_->setText(QString::number(alpha(), 'f', 2));
    emit alphaChanged(alpha());
  });
  alpha_label_->setText(QString::number(alpha(), 'f', 2));
  clear(tr("Open a depth or RGB image (File ▸ Open image…) with an image-to-mesh model to see it here beside its "
           "reconstruction."));
}

void ImagePanel::clear(const QString& hint) {
  setPlaying(false);
  image_ = QImage();
  caption_->setText(hint);
  frames_ = 0;
  sequence_->hide();
  picture_->update();
}

void ImagePanel::setImage(const QImage& image, const QString& caption) {
  image_ = image;
  caption_->setText(caption);
  picture_->update();
}

QString ImagePanel::caption() const { return caption_->text(); }

void ImagePanel::setFrameCount(int frames) {
  setPlaying(false);
  frames_ = std::max(0, frames);
  {
    const QSignalBlocker block(frame_slider_);
    frame_slider_->setRange(0, std::max(0, frames_ - 1));
    frame_slider_->setValue(0);
  }
  showFrameLabel();
  sequence_->setVisible(frames_ > 1);
}

int ImagePanel::frame() const { return frame_slider_->value(); }

void ImagePanel::setFrame(int frame) { frame_slider_->setValue(frame); }

double ImagePanel::alpha() const { return static_cast<double>(alpha_slider_->value()) / kAlphaSteps; }

void ImagePanel::setAlpha(double alpha) {
  alpha_slider_->setValue(static_cast<int>(std::lround(std::clamp(alpha, kMinAlpha, 1.0) * kAlphaSteps)));
}

void ImagePanel::setPlaying(bool playing) {
  if (playing && frames_ > 1) timer_.start();
  else timer_.stop();
  const QSignalBlocker block(play_);
  play_->setChecked(timer_.isActive());
  play_->setText(timer_.isActive() ? tr("Pause") : tr("Play"));
}

void ImagePanel::showFrameLabel() { frame_label_->setText(tr("%1 / %2").arg(frame() + 1).arg(frames_)); }

bool ImagePanel::eventFilter(QObject* watched, QEvent* event) {
  if (watched == picture_ && event->type() == QEvent::Paint) {
    QPainter painter(picture_);
    painter.fillRect(picture_->rect(), palette().window());
    if (!image_.isNull()) {
      // Whole pixels, nearest neighbour: a 64-pixel depth map stays a grid of measurements.
      const QSize fitted = image_.size().scaled(picture_->size(), Qt::KeepAspectRatio);
      const QRect target(QPoint((picture_->width() - fitted.width()) / 2, (picture_->height() - fitted.height()) / 2), fitted);
      painter.drawImage(target, image_);
    }
    return true;
  }
  return QWidget::eventFilter(watched, event);
}

}  // namespace demea::studio
