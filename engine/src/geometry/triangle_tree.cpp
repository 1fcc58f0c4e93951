#include "geometry/triangle_tree.hpp"

#include <algorithm>
#include <limits>

#include "demea/template/hierarchy.hpp"

namespace demea::detail {
namespace {

constexpr int kLeafSize = 4;

double squared_distance_to_box(const Eigen::Vector3d& p, const Eigen::Vector3d& lower,
                               const Eigen::Vector3d& upper) {
  const Eigen::Vector3d outside =
      (lower - p).cwiseMax(Eigen::Vector3d::Zero()).cwiseMax(p - upper);
  return outside.squaredNorm();
}

}  // namespace

TriangleTree::TriangleTree(const Vertices& V, const Faces& F) : V_(V), F_(F) {
  const int n = static_cast<int>(F.rows());
  order_.resize(static_cast<size_t>(n));
  centroids_.resize(static_cast<size_t>(n));
  for (int f = 0; f < n; ++f) {
    order_[static_cast<size_t>(f)] = f;
    centroids_[static_cast<size_t>(f)] =
        (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
  }
  nodes_.reserve(static_cast<size_t>(2 * n / kLeafSize + 2));
  build(0, n);
}

int TriangleTree::build(int begin, int end) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d lower = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d upper = -lower;
  Eigen::Vector3d centroid_lower = lower, centroid_upper = upper;
  for (int i = begin; i < end; ++i) {
    const int f = order_[static_cast<size_t>(i)];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d corner = V_.row(F_(f, k)).transpose();
      lower = lower.cwiseMin(corner);
      upper = upper.cwiseMax(corner);
    }
    centroid_lower = centroid_lower.cwiseMin(centroids_[static_cast<size_t>(f)]);
    centroid_upper = centroid_upper.cwiseMax(centroids_[static_cast<size_t>(f)]);
  }
  nodes_[static_cast<size_t>(index)].lower = lower;
  nodes_[static_cast<size_t>(index)].upper = upper;
  if (end - begin <= kLeafSize) {
    nodes_[static_cast<size_t>(index)].begin = begin;
    nodes_[static_cast<size_t>(index)].end = end;
    return index;
  }
  int axis = 0;
  (centroid_upper - centroid_lower).maxCoeff(&axis);
  const int middle = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + middle, order_.begin() + end,
                   [&](int f, int g) {
                     const double cf = centroids_[static_cast<size_t>(f)][axis];
                     const double cg = centroids_[static_cast<size_t>(g)][axis];
                     return cf != cg ? cf < cg : f < g;
                   });
  const int left = build(begin, middle);
  const int right = build(middle, end);
  nodes_[static_cast<size_t>(index)].left = left;
  nodes_[static_cast<size_t>(index)].right = right;
  return index;
}

void TriangleTree::test_face(int f, const Eigen::Vector3d& p, ClosestTriangle& best) const {
  const Eigen::Vector3d a = V_.row(F_(f, 0)).transpose(), b = V_.row(F_(f, 1)).transpose(),
                        c = V_.row(F_(f, 2)).transpose();
  const Eigen::Vector3d weights = closest_point_barycentric(p, a, b, c);
  const double d2 = (p - (weights[0] * a + weights[1] * b + weights[2] * c)).squaredNorm();
  if (best.face < 0 || d2 < best.squared_distance || (d2 == best.squared_distance && f < best.face)) {
    best.face = f;
    best.squared_distance = d2;
    best.barycentric = weights;
  }
}

ClosestTriangle TriangleTree::closest(const Eigen::Vector3d& p) const {
  ClosestTriangle best;
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const Node& node = nodes_[static_cast<size_t>(stack.back())];
    stack.pop_back();
    if (best.face >= 0 && squared_distance_to_box(p, node.lower, node.upper) > best.squared_distance)
      continue;
    if (node.left < 0) {
      for (int i = node.begin; i < node.end; ++i) test_face(order_[static_cast<size_t>(i)], p, best);
      continue;
    }
    const Node& left = nodes_[static_cast<size_t>(node.left)];
    const Node& right = nodes_[static_cast<size_t>(node.right)];
    const bool left_first = squared_distance_to_box(p, left.lower, left.upper) <=
                            squared_distance_to_box(p, right.lower, right.upper);
    // The nearer child goes on top so it is searched first and tightens the bound.
    stack.push_back(left_first ? node.right : node.left);
    stack.push_back(left_first ? node.left : node.right);
  }
  return best;
}

}  // namespace demea::detail
