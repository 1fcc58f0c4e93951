#include "demea/geometry/mirror_plane.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <string>

#include "demea/core/error.hpp"
#include "demea/geometry/point_grid.hpp"

namespace demea {

namespace {

constexpr Eigen::Index kMaxSamples = 4000;

double box_diagonal(const Vertices& points) {
  return std::max(1e-300, (points.colwise().maxCoeff() - points.colwise().minCoeff()).norm());
}

std::vector<Eigen::Index> sample_rows(Eigen::Index n) {
  std::vector<Eigen::Index> rows;
  const Eigen::Index stride = std::max<Eigen::Index>(1, (n + kMaxSamples - 1) / kMaxSamples);
  for (Eigen::Index i = 0; i < n; i += stride) rows.push_back(i);
  return rows;
}

double mean_mirror_distance(const Vertices& points, const PointGrid& grid, const std::vector<Eigen::Index>& rows,
                            const MirrorPlane& plane) {
  double sum = 0;
  for (Eigen::Index i : rows) {
    double d = 0;
    grid.nearest(plane.reflect(points.row(i).transpose()), &d);
    sum += d;
  }
  return sum / static_cast<double>(rows.size());
}

// One mirror-ICP round: each sample p pairs with q, the point nearest p's reflection; for a true
// mirror pair p - q is parallel to the normal and (p + q) / 2 lies on the plane. The normal is the
// principal direction of the pairs' differences (sign kept towards the old normal), the offset the
// mean of n . (p + q) / 2.
MirrorPlane refit(const Vertices& points, const PointGrid& grid, const std::vector<Eigen::Index>& rows,
                  const MirrorPlane& plane) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> pairs;
  for (Eigen::Index i : rows) {
    const Eigen::Vector3d p = points.row(i).transpose();
    const Eigen::Vector3d q = points.row(grid.nearest(plane.reflect(p))).transpose();
    const Eigen::Vector3d d = p - q;
    scatter += d * d.transpose();
    pairs.emplace_back(p, q);
  }
  if (scatter.trace() <= 0) return plane;  // every point on the plane or its own mirror
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  Eigen::Vector3d normal = eigen.eigenvectors().col(2).normalized();
  if (normal.dot(plane.normal) < 0) normal = -normal;
  double offset = 0;
  for (const auto& [p, q] : pairs) offset += normal.dot(0.5 * (p + q));
  return {normal, offset / static_cast<double>(pairs.size())};
}

}  // namespace

MirrorPlane axis_mirror_plane(const Vertices& points, int axis) {
  if (axis < 0 || axis > 2) throw Error("mirror plane: axis " + std::to_string(axis) + " is not 0 (x), 1 (y) or 2 (z)");
  if (points.rows() == 0) throw Error("mirror plane: no points");
  MirrorPlane plane;
  plane.normal = Eigen::Vector3d::Unit(axis);
  plane.offset = 0.5 * (points.col(axis).minCoeff() + points.col(axis).maxCoeff());
  return plane;
}

double mirror_error(const Vertices& points, const MirrorPlane& plane) {
  const PointGrid grid(points);
  const double diagonal = box_diagonal(points);
  return mean_mirror_distance(points, grid, sample_rows(points.rows()), plane) / diagonal;
}

std::optional<DetectedMirror> detect_mirror_plane(const Vertices& points, double tolerance) {
  if (points.rows() < 2) return std::nullopt;
  const PointGrid grid(points);
  const auto rows = sample_rows(points.rows());
  const double diagonal = box_diagonal(points);
  const Eigen::Vector3d centroid = points.colwise().mean().transpose();
  const Eigen::MatrixXd centred = points.rowwise() - centroid.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> principal(centred.transpose() * centred);
  std::vector<Eigen::Vector3d> normals = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  for (int a = 2; a >= 0; --a) normals.push_back(principal.eigenvectors().col(a).normalized());
  std::optional<DetectedMirror> best;
  for (const Eigen::Vector3d& n : normals) {
    MirrorPlane plane{n, n.dot(centroid)};
    double error = mean_mirror_distance(points, grid, rows, plane) / diagonal;
    for (int round = 0; round < 8; ++round) {
      const MirrorPlane next = refit(points, grid, rows, plane);
      const double next_error = mean_mirror_distance(points, grid, rows, next) / diagonal;
      if (!(next_error < error)) break;
      plane = next;
      error = next_error;
    }
    if (!best || error < best->error) best = DetectedMirror{plane, error};
  }
  if (!best || best->error > tolerance) return std::nullopt;
  return best;
}

}  // namespace demea
