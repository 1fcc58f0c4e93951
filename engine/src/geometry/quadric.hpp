#pragma once
// Garland-Heckbert error quadrics: Q(x) = x^T A x + 2 b^T x + c, the (weighted) sum of squared
// distances from x to a set of planes. Shared by the CoMA hierarchy and the ED-graph decimation.
#include <Eigen/Core>
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea::detail {

struct Quadric {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double c = 0.0;

  // weight * (n . x + d)^2 for the plane through `point` with unit normal `unit_normal`.
  static Quadric plane(const Eigen::Vector3d& unit_normal, const Eigen::Vector3d& point,
                       double weight = 1.0) {
    const double d = -unit_normal.dot(point);
    Quadric q;
    q.A = weight * unit_normal * unit_normal.transpose();
    q.b = weight * d * unit_normal;
    q.c = weight * d * d;
    return q;
  }

  double operator()(const Eigen::Vector3d& x) const { return x.dot(A * x) + 2.0 * b.dot(x) + c; }

  Quadric& operator+=(const Quadric& other) {
    A += other.A;
    b += other.b;
    c += other.c;
    return *this;
  }
  friend Quadric operator+(Quadric left, const Quadric& right) { return left += right; }
};

class CollapseMesh;

enum class PlaneWeight {
  unit,  // every face plane and boundary plane counts once (CoMA)
  area,  // face planes weighted by area, boundary planes by squared side length (Garland-Heckbert)
};

// Per vertex: the planes of its live faces in `topology`, plus, for each boundary edge (one face)
// at the vertex, the plane through the edge perpendicular to its face, so that boundary vertices
// slide along straight boundary lines for free but not off them. Zero-area faces add nothing.
std::vector<Quadric> vertex_quadrics(const Vertices& V, const CollapseMesh& topology,
                                     PlaneWeight weight);

}  // namespace demea::detail
