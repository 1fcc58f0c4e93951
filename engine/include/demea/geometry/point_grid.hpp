#pragma once
// Nearest-point queries over a fixed point set, by a uniform grid of about two points per cell.
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea {

class PointGrid {
 public:
  // The points must outlive the grid. Throws demea::Error for an empty set or non-finite points.
  explicit PointGrid(const Vertices& points);

  // Index of the point nearest q (the smallest index among equally near ones), and its distance.
  int nearest(const Eigen::Vector3d& q, double* distance = nullptr) const;

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const;
  long long key(const Eigen::Vector3i& c) const;

  const Vertices& points_;
  Eigen::Vector3d origin_;
  double cell_ = 1.0;
  Eigen::Vector3i cells_;
  std::vector<int> start_, order_;  // points of cell k: order_[start_[k] .. start_[k + 1])
};

}  // namespace demea
