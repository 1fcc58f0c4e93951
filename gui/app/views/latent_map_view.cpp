#include "views/latent_map_view.hpp"

#include <QElapsedTimer>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>

namespace demea::studio {

namespace {

constexpr double kMarginLeft = 52, kMarginBottom = 40, kMarginTop = 10, kMarginRight = 10;
constexpr double kClickSlopPixels = 4, kPathStepPixels = 2;
constexpr int kDotRadius = 1;  // dots of 3 x 3 pixels
constexpr int kLegendRows = 12;

double nice_step(double range) {
  const double raw = range / 5, magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (raw <= m * magnitude) return m * magnitude;
  return 10 * magnitude;
}

}  // namespace

LatentMapView::LatentMapView(QWidget* parent) : QWidget(parent) {
  setMouseTracking(true);
  setMinimumSize(240, 200);
  setAttribute(Qt::WA_OpaquePaintEvent);
}

void LatentMapView::setMap(std::shared_ptr<const LatentMap> map) {
  map_ = std::move(map);
  colors_.assign(map_ ? static_cast<size_t>(map_->size()) : 0, qRgb(120, 120, 120));
  hovered_ = card_index_ = -1;
  path_.clear();
  fitView();
}

void LatentMapView::setColors(std::vector<QRgb> colors) {
  if (map_ && colors.size() == static_cast<size_t>(map_->size())) colors_ = std::move(colors);
  dots_stale_ = true;
  update();
}

void LatentMapView::setLegend(const QString& title, std::vector<LegendEntry> entries, bool gradient) {
  legend_title_ = title;
  legend_ = std::move(entries);
  legend_gradient_ = gradient;
  update();
}

void LatentMapView::setAxisTitles(const QString& x, const QString& y) {
  x_title_ = x;
  y_title_ = y;
  update();
}

void LatentMapView::setCurrent(const std::optional<Eigen::Vector2d>& point) {
  current_ = point;
  update();
}

void LatentMapView::setPath(std::vector<Eigen::Vector2d> path) {
  path_ = std::move(path);
  update();
}

void LatentMapView::setHoverCard(int index, const QString& text, const QImage& thumbnail) {
  card_index_ = index;
  card_text_ = text;
  card_thumbnail_ = thumbnail;
  update();
}

QRectF LatentMapView::plotRect() const {
  return QRectF(kMarginLeft, kMarginTop, std::max(1.0, width() - kMarginLeft - kMarginRight),
                std::max(1.0, height() - kMarginTop - kMarginBottom));
}

QPointF LatentMapView::toScreen(const Eigen::Vector2d& p) const {
  const QPointF middle = plotRect().center();
  return {middle.x() + (p.x() - centre_.x()) * scale_, middle.y() - (p.y() - centre_.y()) * scale_};
}

Eigen::Vector2d LatentMapView::toMap(const QPointF& pixel) const {
  const QPointF middle = plotRect().center();
  return {centre_.x() + (pixel.x() - middle.x()) / scale_, centre_.y() - (pixel.y() - middle.y()) / scale_};
}

void LatentMapView::fitView() {
  dots_stale_ = true;
  update();
  if (!map_) return;
  const Eigen::AlignedBox2d& box = map_->bounds();
  centre_ = box.center();
  const Eigen::Vector2d extent = box.sizes().cwiseMax(1e-9) * 1.08;
  const QRectF plot = plotRect();
  scale_ = std::min(plot.width() / extent.x(), plot.height() / extent.y());
  if (!std::isfinite(scale_) || scale_ <= 0) scale_ = 1;
}

void LatentMapView::renderDots() {
  dots_stale_ = false;
  dots_ = QImage(size(), QImage::Format_ARGB32_Premultiplied);
  dots_.fill(Qt::transparent);
  if (!map_) return;
  const QRect plot = plotRect().toAlignedRect();
  const int x0 = std::max(0, plot.left()), x1 = std::min(dots_.width() - 1, plot.right());
  const int y0 = std::max(0, plot.top()), y1 = std::min(dots_.height() - 1, plot.bottom());
  const auto& points = map_->points();
  for (int i = 0; i < map_->size(); ++i) {
    const QPointF s = toScreen(points.row(i).transpose());
    const int cx = static_cast<int>(std::lround(s.x())), cy = static_cast<int>(std::lround(s.y()));
    const QRgb color = colors_[static_cast<size_t>(i)] | 0xff000000u;
    for (int y = std::max(y0, cy - kDotRadius); y <= std::min(y1, cy + kDotRadius); ++y) {
      auto* line = reinterpret_cast<QRgb*>(dots_.scanLine(y));
      for (int x = std::max(x0, cx - kDotRadius); x <= std::min(x1, cx + kDotRadius); ++x) line[x] = color;
    }
  }
}

void LatentMapView::resizeEvent(QResizeEvent* event) {
  QWidget::resizeEvent(event);
  fitView();
}

void LatentMapView::paintEvent(QPaintEvent*) {
  QElapsedTimer clock;
  clock.start();
  if (dots_stale_ || dots_.size() != size()) renderDots();
  QPainter painter(this);
  painter.fillRect(rect(), palette().base());
  const QRectF plot = plotRect();
  if (!map_) {
    painter.setPen(palette().color(QPalette::PlaceholderText));
    painter.drawText(rect(), Qt::AlignCenter | Qt::TextWordWrap,
                     tr("No latent map yet: open a model and its dataset, then Compute map."));
    last_paint_ms_ = static_cast<double>(clock.nsecsElapsed()) / 1e6;
    return;
  }
  drawAxes(painter, plot);
  painter.drawImage(0, 0, dots_);
  painter.setRenderHint(QPainter::Antialiasing);
  painter.setClipRect(plot);
  if (path_.size() >= 2) {
    QPainterPath line;
    line.moveTo(toScreen(path_.front()));
    for (size_t i = 1; i < path_.size(); ++i) line.lineTo(toScreen(path_[i]));
    painter.setPen(QPen(QColor(255, 140, 0), 2.5));
    painter.setBrush(Qt::NoBrush);
    painter.drawPath(line);
    painter.setBrush(QColor(255, 140, 0));
    painter.drawEllipse(toScreen(path_.front()), 4, 4);
  }
  if (hovered_ >= 0) {
    painter.setPen(QPen(Qt::black, 2));
    painter.setBrush(Qt::NoBrush);
    painter.drawEllipse(toScreen(map_->point(hovered_)), 6, 6);
  }
  if (current_) {
    const QPointF c = toScreen(*current_);
    painter.setPen(QPen(Qt::black, 3));
    painter.drawLine(c - QPointF(11, 0), c + QPointF(11, 0));
    painter.drawLine(c - QPointF(0, 11), c + QPointF(0, 11));
    painter.setPen(QPen(Qt::white, 1.5));
    painter.setBrush(QColor(220, 30, 30));
    painter.drawEllipse(c, 5.5, 5.5);
  }
  painter.setClipping(false);
  drawLegend(painter, plot);
  drawCard(painter);
  last_paint_ms_ = static_cast<double>(clock.nsecsElapsed()) / 1e6;
}

void LatentMapView::drawAxes(QPainter& painter, const QRectF& plot) const {
  const QColor ink = palette().color(QPalette::Text), faint = palette().color(QPalette::Mid);
  painter.setPen(faint);
  painter.drawRect(plot);
  const Eigen::Vector2d low = toMap(plot.bottomLeft()), high = toMap(plot.topRight());
  const QFontMetrics metrics(font());
  for (int axis = 0; axis < 2; ++axis) {
    const double step = nice_step(high(axis) - low(axis));
    for (double v = std::ceil(low(axis) / step) * step; v <= high(axis); v += step) {
      const QString text = QString::number(std::abs(v) < step * 1e-6 ? 0.0 : v, 'g', 3);
      if (axis == 0) {
        const double x = toScreen({v, 0}).x();
        painter.setPen(faint);
        painter.drawLine(QPointF(x, plot.bottom()), QPointF(x, plot.bottom() + 4));
        painter.setPen(ink);
        painter.drawText(QRectF(x - 30, plot.bottom() + 4, 60, metrics.height()), Qt::AlignHCenter, text);
      } else {
        const double y = toScreen({0, v}).y();
        painter.setPen(faint);
        painter.drawLine(QPointF(plot.left() - 4, y), QPointF(plot.left(), y));
        painter.setPen(ink);
        painter.drawText(QRectF(0, y - metrics.height() / 2.0, plot.left() - 6, metrics.height()),
                         Qt::AlignRight | Qt::AlignVCenter, text);
      }
    }
  }
  painter.setPen(ink);
  painter.drawText(QRectF(plot.left(), height() - metrics.height() - 2, plot.width(), metrics.height()),
                   Qt::AlignHCenter, x_title_);
  painter.save();
  painter.translate(metrics.height() / 2.0 + 1, plot.center().y());
  painter.rotate(-90);
  painter.drawText(QRectF(-plot.height() / 2, -metrics.height() / 2.0, plot.height(), metrics.height()),
                   Qt::AlignHCenter, y_title_);
  painter.restore();
}

void LatentMapView::drawLegend(QPainter& painter, const QRectF& plot) const {
  if (legend_.empty()) return;
  const QFontMetrics metrics(font());
  const int rows = legend_gradient_ ? 2 : std::min<int>(static_cast<int>(legend_.size()), kLegendRows);
  const bool more = !legend_gradient_ && static_cast<int>(legend_.size()) > kLegendRows;
  int text_width = metrics.horizontalAdvance(legend_title_);
  for (int i = 0; i < rows; ++i)
    text_width = std::max(text_width, metrics.horizontalAdvance(legend_[legend_gradient_ ? (i == 0 ? 0 : legend_.size() - 1) : static_cast<size_t>(i)].name) + 18);
  const double line = metrics.height() + 2;
  const double box_height = line * (1 + rows + (more ? 1 : 0)) + (legend_gradient_ ? line : 0) + 8;
  const QRectF box(plot.right() - text_width - 16, plot.top() + 6, text_width + 10, box_height);
  painter.setPen(palette().color(QPalette::Mid));
  QColor fill = palette().color(QPalette::Base);
  fill.setAlpha(225);
  painter.setBrush(fill);
  painter.drawRoundedRect(box, 4, 4);
  painter.setPen(palette().color(QPalette::Text));
  double y = box.top() + 4;
  painter.drawText(QRectF(box.left() + 5, y, box.width() - 10, line), Qt::AlignLeft, legend_title_);
  y += line;
  if (legend_gradient_) {
    QLinearGradient ramp(box.left() + 5, 0, box.right() - 5, 0);
    for (size_t i = 0; i < legend_.size(); ++i)
      ramp.setColorAt(legend_.size() > 1 ? static_cast<double>(i) / static_cast<double>(legend_.size() - 1) : 0, legend_[i].color);
    painter.fillRect(QRectF(box.left() + 5, y + 2, box.width() - 10, line - 4), ramp);
    y += line;
    painter.drawText(QRectF(box.left() + 5, y, box.width() - 10, line), Qt::AlignLeft, legend_.front().name);
    painter.drawText(QRectF(box.left() + 5, y, box.width() - 10, line), Qt::AlignRight, legend_.back().name);
    return;
  }
  for (int i = 0; i < rows; ++i, y += line) {
    const LegendEntry& entry = legend_[static_cast<size_t>(i)];
    painter.fillRect(QRectF(box.left() + 5, y + 3, 10, line - 6), entry.color);
    painter.drawText(QRectF(box.left() + 20, y, box.width() - 25, line), Qt::AlignLeft, entry.name);
  }
  if (more) painter.drawText(QRectF(box.left() + 5, y, box.width() - 10, line), Qt::AlignLeft,
                             tr("… %1 more").arg(legend_.size() - kLegendRows));
}

void LatentMapView::drawCard(QPainter& painter) const {
  if (hovered_ < 0 || card_index_ != hovered_ || card_text_.isEmpty()) return;
  const QFontMetrics metrics(font());
  const QRect text_box = metrics.boundingRect(QRect(0, 0, 260, 400), Qt::TextWordWrap, card_text_);
  const int thumb = card_thumbnail_.isNull() ? 0 : card_thumbnail_.height();
  const QSizeF size(std::max(text_box.width(), card_thumbnail_.width()) + 12, text_box.height() + thumb + 14);
  QPointF corner = cursor_ + QPointF(16, 16);
  if (corner.x() + size.width() > width()) corner.setX(cursor_.x() - 16 - size.width());
  if (corner.y() + size.height() > height()) corner.setY(std::max(0.0, cursor_.y() - 16 - size.height()));
  const QRectF card(corner, size);
  painter.setPen(palette().color(QPalette::Mid));
  painter.setBrush(palette().color(QPalette::ToolTipBase));
  painter.drawRoundedRect(card, 4, 4);
  if (thumb > 0) painter.drawImage(QPointF(card.left() + (card.width() - card_thumbnail_.width()) / 2, card.top() + 6), card_thumbnail_);
  painter.setPen(palette().color(QPalette::ToolTipText));
  painter.drawText(QRectF(card.left() + 6, card.top() + 8 + thumb, text_box.width(), text_box.height()),
                   Qt::TextWordWrap, card_text_);
}

void LatentMapView::updateHover(const QPointF& pixel) {
  cursor_ = pixel;
  const int index = map_ && plotRect().contains(pixel) ? map_->nearest_point(toMap(pixel), kPickRadiusPixels / scale_) : -1;
  if (index != hovered_) {
    hovered_ = index;
    emit hovered(index);
  }
  update();  // the card follows the cursor
}

void LatentMapView::mousePressEvent(QMouseEvent* event) {
  const QPointF pixel = event->position();
  press_pixel_ = pixel;
  if (!map_) return;
  if (event->button() == Qt::RightButton || event->button() == Qt::MiddleButton) {
    gesture_ = Gesture::Pan;
    return;
  }
  if (event->button() != Qt::LeftButton) return;
  if (path_mode_ || (event->modifiers() & Qt::ShiftModifier)) {
    gesture_ = Gesture::Path;
    path_ = {toMap(pixel)};
    update();
    return;
  }
  pressed_sample_ = map_->nearest_point(toMap(pixel), kPickRadiusPixels / scale_);
  if (pressed_sample_ >= 0) {
    gesture_ = Gesture::Pressed;
    return;
  }
  gesture_ = Gesture::Cursor;
  emit cursorPressed();
  const Eigen::Vector2d p = toMap(pixel);
  emit cursorMoved(QPointF(p.x(), p.y()));
}

void LatentMapView::mouseMoveEvent(QMouseEvent* event) {
  const QPointF pixel = event->position();
  switch (gesture_) {
    case Gesture::None:
      updateHover(pixel);
      return;
    case Gesture::Pan: {
      const QPointF delta = pixel - press_pixel_;
      press_pixel_ = pixel;
      centre_ -= Eigen::Vector2d(delta.x(), -delta.y()) / scale_;
      dots_stale_ = true;
      update();
      return;
    }
    case Gesture::Path:
      if (QLineF(toScreen(path_.back()), pixel).length() >= kPathStepPixels) path_.push_back(toMap(pixel));
      cursor_ = pixel;
      update();
      return;
    case Gesture::Pressed:
      if (QLineF(press_pixel_, pixel).length() < kClickSlopPixels) return;
      gesture_ = Gesture::Cursor;  // dragged off the sample: decode under the cursor
      emit cursorPressed();
      [[fallthrough]];
    case Gesture::Cursor: {
      cursor_ = pixel;
      const Eigen::Vector2d p = toMap(pixel);
      emit cursorMoved(QPointF(p.x(), p.y()));
      return;
    }
  }
}

void LatentMapView::mouseReleaseEvent(QMouseEvent* event) {
  const Gesture gesture = gesture_;
  gesture_ = Gesture::None;
  if (gesture == Gesture::Pressed) emit sampleClicked(pressed_sample_);
  if (gesture == Gesture::Cursor) emit cursorReleased();
  if (gesture == Gesture::Path) {
    if (path_.size() < 2) path_.clear();
    QVector<QPointF> points;
    for (const Eigen::Vector2d& p : path_) points.push_back(QPointF(p.x(), p.y()));
    update();
    if (points.size() >= 2) emit pathDrawn(points);
  }
  updateHover(event->position());
}

void LatentMapView::mouseDoubleClickEvent(QMouseEvent* event) {
  if (event->button() == Qt::RightButton) fitView();  // right double-click: the whole map again
}

void LatentMapView::wheelEvent(QWheelEvent* event) {
  if (!map_) return;
  const Eigen::Vector2d anchor = toMap(event->position());
  const double factor = std::pow(1.0015, event->angleDelta().y());
  scale_ = std::clamp(scale_ * factor, 1e-6, 1e9);
  // Keep the point under the cursor where it is.
  centre_ += anchor - toMap(event->position());
  dots_stale_ = true;
  update();
}

void LatentMapView::leaveEvent(QEvent*) {
  if (hovered_ >= 0) {
    hovered_ = -1;
    emit hovered(-1);
  }
  update();
}

}  // namespace demea::studio
