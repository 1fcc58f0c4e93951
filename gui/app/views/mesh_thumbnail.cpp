#include "views/mesh_thumbnail.hpp"

#include <Eigen/Geometry>
#include <QPainter>
#include <QPolygonF>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace demea::studio {

QImage render_mesh_thumbnail(const Vertices& V, const Faces& F, int size) {
  QImage image(std::max(1, size), std::max(1, size), QImage::Format_ARGB32_Premultiplied);
  image.fill(Qt::transparent);
  if (V.rows() == 0 || F.rows() == 0 || !V.allFinite() || F.maxCoeff() >= V.rows() || F.minCoeff() < 0) return image;
  const Eigen::RowVector3d low = V.colwise().minCoeff(), high = V.colwise().maxCoeff();
  const double extent = std::max({high.x() - low.x(), high.y() - low.y(), 1e-12});
  const double scale = (size - 4) / extent;
  const Eigen::RowVector3d centre = (low + high) / 2;
  std::vector<int> order(static_cast<size_t>(F.rows()));
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> depth(order.size());
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    depth[static_cast<size_t>(f)] = V(F(f, 0), 2) + V(F(f, 1), 2) + V(F(f, 2), 2);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return depth[static_cast<size_t>(a)] < depth[static_cast<size_t>(b)]; });
  QPainter painter(&image);
  painter.setRenderHint(QPainter::Antialiasing, false);
  painter.setPen(Qt::NoPen);
  for (int f : order) {
    const Eigen::RowVector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d normal = Eigen::Vector3d(b - a).cross(Eigen::Vector3d(c - a)).normalized();
    const double light = std::isfinite(normal.z()) ? std::abs(normal.z()) : 0;
    const int shade = static_cast<int>(70 + 170 * light);
    painter.setBrush(QColor(shade, shade, std::min(255, shade + 12)));
    QPolygonF triangle;
    for (const Eigen::RowVector3d& p : {a, b, c})
      triangle << QPointF(size / 2.0 + (p.x() - centre.x()) * scale, size / 2.0 - (p.y() - centre.y()) * scale);
    painter.drawPolygon(triangle);
  }
  return image;
}

}  // namespace demea::studio
