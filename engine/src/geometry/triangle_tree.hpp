#pragma once
// Exact closest-triangle queries through a bounding-box tree over the triangles: a subtree is
// skipped only when its box is strictly farther than the best triangle found so far, so the answer
// equals a brute-force scan (ties go to the lower face index).
#include <Eigen/Core>
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea::detail {

struct ClosestTriangle {
  int face = -1;
  double squared_distance = 0.0;
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();  // for the face's three corners
};

class TriangleTree {
 public:
  TriangleTree(const Vertices& V, const Faces& F);  // F must be non-empty
  ClosestTriangle closest(const Eigen::Vector3d& p) const;

 private:
  struct Node {
    Eigen::Vector3d lower, upper;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int begin = 0, end = 0;     // leaf range in order_
  };
  int build(int begin, int end);
  void test_face(int f, const Eigen::Vector3d& p, ClosestTriangle& best) const;

  const Vertices& V_;
  const Faces& F_;
  std::vector<int> order_;
  std::vector<Eigen::Vector3d> centroids_;
  std::vector<Node> nodes_;
};

}  // namespace demea::detail
