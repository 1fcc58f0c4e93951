#include "demea/geometry/point_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "demea/core/error.hpp"

namespace demea {

PointGrid::PointGrid(const Vertices& points) : points_(points) {
  if (points.rows() == 0) throw Error("point grid: no points");
  if (!points.allFinite()) throw Error("point grid: a point is not finite");
  const Eigen::Vector3d lo = points.colwise().minCoeff().transpose(), hi = points.colwise().maxCoeff().transpose();
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(1e-12);
  // About two points per cell over the bounding box, at most 2^21 cells per axis.
  const double volume = extent.prod();
  cell_ = std::cbrt(2.0 * volume / static_cast<double>(points.rows()));
  cell_ = std::max({cell_, extent.maxCoeff() / 2.0e6, 1e-12});
  origin_ = lo;
  for (int a = 0; a < 3; ++a) cells_(a) = std::max(1, static_cast<int>(std::ceil(extent(a) / cell_)));
  const auto cell_count = static_cast<size_t>(cells_.cast<long long>().prod());
  if (cell_count > 8 * static_cast<size_t>(points.rows()) + 64) {
    // A flat or elongated set: coarser cells keep the table near the point count.
    cell_ *= std::cbrt(static_cast<double>(cell_count) / (8.0 * static_cast<double>(points.rows()) + 64));
    for (int a = 0; a < 3; ++a) cells_(a) = std::max(1, static_cast<int>(std::ceil(extent(a) / cell_)));
  }
  const auto total = static_cast<size_t>(cells_.cast<long long>().prod());
  start_.assign(total + 1, 0);
  std::vector<long long> keys(static_cast<size_t>(points.rows()));
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    keys[static_cast<size_t>(i)] = key(cell_of(points.row(i).transpose()));
    ++start_[static_cast<size_t>(keys[static_cast<size_t>(i)]) + 1];
  }
  for (size_t k = 0; k < total; ++k) start_[k + 1] += start_[k];
  order_.resize(static_cast<size_t>(points.rows()));
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    order_[static_cast<size_t>(fill[static_cast<size_t>(keys[static_cast<size_t>(i)])]++)] = static_cast<int>(i);
}

Eigen::Vector3i PointGrid::cell_of(const Eigen::Vector3d& p) const {
  Eigen::Vector3i c;
  for (int a = 0; a < 3; ++a)
    c(a) = std::clamp(static_cast<int>(std::floor((p(a) - origin_(a)) / cell_)), 0, cells_(a) - 1);
  return c;
}

long long PointGrid::key(const Eigen::Vector3i& c) const {
  return (static_cast<long long>(c.z()) * cells_.y() + c.y()) * cells_.x() + c.x();
}

int PointGrid::nearest(const Eigen::Vector3d& q, double* distance) const {
  const Eigen::Vector3i center = cell_of(q);
  double best = std::numeric_limits<double>::infinity();
  int best_index = -1;
  // Shells of cells around q's (clamped) cell: a point of the shell at Chebyshev radius r is at
  // least (r - 1) cells from q, and at least q's distance to the grid's box, so the search stops
  // once the larger of the two exceeds the best distance found.
  Eigen::Vector3d outside = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a) {
    const double lo = origin_(a), hi = origin_(a) + cells_(a) * cell_;
    outside(a) = q(a) < lo ? lo - q(a) : (q(a) > hi ? q(a) - hi : 0.0);
  }
  const double offset = outside.norm();
  const auto visit = [&](int x, int y, int z) {
    const auto k = static_cast<size_t>(key({x, y, z}));
    for (int j = start_[k]; j < start_[k + 1]; ++j) {
      const int i = order_[static_cast<size_t>(j)];
      const double d = (points_.row(i).transpose() - q).norm();
      if (d < best || (d == best && i < best_index)) {
        best = d;
        best_index = i;
      }
    }
  };
  const int max_radius = cells_.maxCoeff();
  for (int r = 0; r <= max_radius; ++r) {
    if (best_index >= 0 && std::max(offset, (r - 1) * cell_) > best) break;
    // Only the shell's cells, clamped to the grid: a whole row where z or y lies on the shell,
    // else the row's two ends (visiting the whole cube made a far query cost r^4 cells).
    const int x0 = std::max(0, center.x() - r), x1 = std::min(cells_.x() - 1, center.x() + r);
    for (int z = std::max(0, center.z() - r); z <= std::min(cells_.z() - 1, center.z() + r); ++z)
      for (int y = std::max(0, center.y() - r); y <= std::min(cells_.y() - 1, center.y() + r); ++y) {
        if (std::abs(z - center.z()) == r || std::abs(y - center.y()) == r) {
          for (int x = x0; x <= x1; ++x) visit(x, y, z);
        } else {
          if (center.x() - r >= 0) visit(center.x() - r, y, z);
          if (center.x() + r < cells_.x()) visit(center.x() + r, y, z);
        }
      }
  }
  if (distance) *distance = best;
  return best_index;
}

}  // namespace demea
