#include "demea/render/camera.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>

#include "demea/core/error.hpp"
#include "render/random_draws.hpp"

namespace demea::render {

namespace {

Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d other = std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return axis.cross(other).normalized();
}

Eigen::Vector3d signed_by_largest_component(Eigen::Vector3d axis) {
  Eigen::Index largest = 0;
  axis.cwiseAbs().maxCoeff(&largest);
  return axis(largest) < 0 ? Eigen::Vector3d(-axis) : axis;
}

Eigen::Vector3d principal_axis(const Vertices& V, int which) {
  if (V.rows() == 0) throw Error("cannot find the principal axes of an empty mesh");
  const Eigen::RowVector3d centroid = V.colwise().mean();
  const Eigen::MatrixX3d centred = V.rowwise() - centroid;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(centred.transpose() * centred);
  return signed_by_largest_component(solver.eigenvectors().col(which));  // eigenvalues ascend
}

}  // namespace

Camera look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up, int size,
               double fov_degrees) {
  if (size < 1) throw Error("the image size must be at least 1 pixel");
  if (!(fov_degrees > 0 && fov_degrees < 180)) throw Error("the field of view must be between 0 and 180 degrees");
  const Eigen::Vector3d forward = (target - eye).normalized();
  Eigen::Vector3d image_up = up - up.dot(forward) * forward;
  if (image_up.norm() < 1e-9) throw Error("the camera's up direction is parallel to its view direction");
  const Eigen::Vector3d down = -image_up.normalized(), right = down.cross(forward);
  Camera camera;
  camera.width = camera.height = size;
  camera.fx = camera.fy = 0.5 * size / std::tan(0.5 * fov_degrees * M_PI / 180.0);
  camera.cx = camera.cy = 0.5 * size;
  camera.rotation.row(0) = right.transpose();
  camera.rotation.row(1) = down.transpose();
  camera.rotation.row(2) = forward.transpose();
  camera.translation = -camera.rotation * eye;
  return camera;
}

Eigen::Vector3d facing_axis(const Vertices& V) { return principal_axis(V, 0); }
Eigen::Vector3d long_axis(const Vertices& V) { return principal_axis(V, 2); }

Camera random_view(const Vertices& V_metres, const Eigen::Vector3d& facing, const Eigen::Vector3d& up,
                   const ViewSampling& sampling, std::mt19937_64& rng) {
  const Eigen::Vector3d centre = V_metres.colwise().mean().transpose();
  const double radius = (V_metres.rowwise() - centre.transpose()).rowwise().norm().maxCoeff();
  const double spread = sampling.spread_degrees * M_PI / 180.0;
  const double cos_theta = detail::uniform(rng, std::cos(spread), 1.0), phi = detail::uniform(rng, 0, 2 * M_PI);
  const double sin_theta = std::sqrt(std::max(0.0, 1 - cos_theta * cos_theta));
  const Eigen::Vector3d axis = facing.normalized(), u = any_perpendicular(axis), v = axis.cross(u);
  const Eigen::Vector3d direction = cos_theta * axis + sin_theta * (std::cos(phi) * u + std::sin(phi) * v);
  const double roll = detail::uniform(rng, -spread, spread);
  Eigen::Vector3d image_up = up - up.dot(direction) * direction;
  if (image_up.norm() < 1e-6) image_up = any_perpendicular(direction);
  image_up = Eigen::AngleAxisd(roll, direction) * image_up.normalized();
  const double half_fov = 0.5 * sampling.fov_degrees * M_PI / 180.0;
  const double distance = std::max(radius * sampling.margin / std::sin(half_fov), sampling.near_m + radius);
  return look_at(centre + distance * direction, centre, image_up, sampling.size, sampling.fov_degrees);
}

Eigen::Vector3d random_light(std::mt19937_64& rng) {
  const double cos_theta = detail::uniform(rng, 0.5, 1.0), phi = detail::uniform(rng, 0, 2 * M_PI);
  const double sin_theta = std::sqrt(1 - cos_theta * cos_theta);
  return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), -cos_theta};
}

}  // namespace demea::render
