#pragma once
// LatentMapView: draws a demea::LatentMap (one dot per sample, coloured by the panel), its axes,
// a legend, the current latent, a drawn path and a hover card, and turns the mouse into map
// gestures. Only drawing and gestures: the math is the engine's LatentMap. The dots are drawn
// once into an image and reused, so hovering over 50,000 points costs a blit.
#include <QColor>
#include <QImage>
#include <QPointF>
#include <QVector>
#include <QWidget>
#include <memory>
#include <optional>
#include <vector>

#include "demea/core/latent_map.hpp"

namespace demea::studio {

class LatentMapView : public QWidget {
  Q_OBJECT
 public:
  static constexpr double kPickRadiusPixels = 6;
  struct LegendEntry {
    QString name;
    QColor color;
  };

  explicit LatentMapView(QWidget* parent = nullptr);

  // A new map (nullptr: none) fills the view; colours default to one grey.
  void setMap(std::shared_ptr<const LatentMap> map);
  const LatentMap* map() const { return map_.get(); }
  void setColors(std::vector<QRgb> colors);  // one per sample
  // A legend of named colours; `gradient` draws them as a colour bar from the first to the last.
  void setLegend(const QString& title, std::vector<LegendEntry> entries, bool gradient = false);
  void setAxisTitles(const QString& x, const QString& y);
  // The current latent's place on the map (nullopt: not drawn).
  void setCurrent(const std::optional<Eigen::Vector2d>& point);
  // The path drawn on the map, in map coordinates.
  void setPath(std::vector<Eigen::Vector2d> path);
  const std::vector<Eigen::Vector2d>& path() const { return path_; }
  // When on, a left drag draws a path (Shift+drag always does).
  void setPathMode(bool on) { path_mode_ = on; }
  // What the hover card shows for sample `index`; shown while that sample is hovered.
  void setHoverCard(int index, const QString& text, const QImage& thumbnail);
  int hoveredIndex() const { return hovered_; }
  const QImage& hoverThumbnail() const { return card_thumbnail_; }

  QPointF toScreen(const Eigen::Vector2d& p) const;
  Eigen::Vector2d toMap(const QPointF& pixel) const;
  double lastPaintMilliseconds() const { return last_paint_ms_; }

 signals:
  void hovered(int index);  // -1 when the cursor leaves the samples
  void sampleClicked(int index);
  // A left drag that started off the samples (or moved away from one): the cursor in map coordinates.
  void cursorPressed();
  void cursorMoved(const QPointF& map_point);
  void cursorReleased();
  void pathDrawn(const QVector<QPointF>& map_points);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void leaveEvent(QEvent* event) override;

 private:
  QRectF plotRect() const;
  void fitView();
  void renderDots();
  void updateHover(const QPointF& pixel);
  void drawAxes(QPainter& painter, const QRectF& plot) const;
  void drawLegend(QPainter& painter, const QRectF& plot) const;
  void drawCard(QPainter& painter) const;

  std::shared_ptr<const LatentMap> map_;
  std::vector<QRgb> colors_;
  QString legend_title_, x_title_, y_title_;
  std::vector<LegendEntry> legend_;
  bool legend_gradient_ = false;
  std::optional<Eigen::Vector2d> current_;
  std::vector<Eigen::Vector2d> path_;
  QImage dots_;          // the samples at the current zoom
  bool dots_stale_ = true;
  Eigen::Vector2d centre_ = Eigen::Vector2d::Zero();
  double scale_ = 1;     // pixels per map unit, the same on both axes
  int hovered_ = -1, card_index_ = -1;
  QString card_text_;
  QImage card_thumbnail_;
  QPointF cursor_;
  // The gesture in progress.
  enum class Gesture { None, Pressed, Cursor, Path, Pan } gesture_ = Gesture::None;
  int pressed_sample_ = -1;
  QPointF press_pixel_;
  bool path_mode_ = false;
  double last_paint_ms_ = 0;
};

}  // namespace demea::studio
