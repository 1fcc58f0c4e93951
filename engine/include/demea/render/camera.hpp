#pragma once
// A pinhole camera for the headless renderer (OpenCV convention: x right, y down, z forward, so
// a visible point has camera z > 0 and its depth is that z, as a depth sensor measures it).
#include <Eigen/Core>
#include <random>

#include "demea/geometry/mesh.hpp"

namespace demea::render {

struct Camera {
  int width = 256, height = 256;
  double fx = 0, fy = 0, cx = 0, cy = 0;               // intrinsics in pixels
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // world -> camera
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   // x_camera = rotation x_world + translation

  Eigen::Vector3d to_camera(const Eigen::Vector3d& world) const { return rotation * world + translation; }
  // Pixel coordinates (column, row) of a camera-space point; pixel (i, j) spans [i, i+1) x [j, j+1).
  Eigen::Vector2d project(const Eigen::Vector3d& camera_point) const {
    return {fx * camera_point.x() / camera_point.z() + cx, fy * camera_point.y() / camera_point.z() + cy};
  }
  Eigen::Vector3d position() const { return -rotation.transpose() * translation; }
};

// A square camera of `size` pixels and a horizontal field of view of `fov_degrees`, at `eye`,
// looking at `target`, with `up` (not parallel to the view direction) pointing up in the image.
Camera look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up, int size,
               double fov_degrees);

// How random views of a mesh are drawn (see random_view).
struct ViewSampling {
  int size = 256;
  double fov_degrees = 60;
  double spread_degrees = 30;  // largest angle between a view direction and the mesh's facing axis
  double near_m = 0.3;         // the sensor's nearest depth: no vertex comes closer
  double margin = 1.15;        // the bounding sphere fills 1/margin of the image
};

// The axis a mesh is seen best along: its smallest principal axis (the normal of a hand's palm,
// of a sheet, of a body's front). Its largest principal axis is the image's up direction. Both
// are signed so that their largest component is positive, so they depend on the mesh alone.
Eigen::Vector3d facing_axis(const Vertices& V);
Eigen::Vector3d long_axis(const Vertices& V);

// A camera looking at the centroid of V (metres) from a direction drawn uniformly in the cone of
// half-angle spread_degrees around `facing`, rolled by a uniform angle in +-spread_degrees about
// the view axis, at the distance where the bounding sphere fits the field of view (never nearer
// than near_m to any vertex). Deterministic for the generator's state.
Camera random_view(const Vertices& V_metres, const Eigen::Vector3d& facing, const Eigen::Vector3d& up,
                   const ViewSampling& sampling, std::mt19937_64& rng);

// A unit light direction (pointing from the surface towards the light) drawn uniformly in the cone
// of 60 degrees around the direction towards the camera, in camera coordinates.
Eigen::Vector3d random_light(std::mt19937_64& rng);

}  // namespace demea::render
