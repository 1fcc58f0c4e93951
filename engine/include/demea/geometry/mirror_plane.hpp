#pragma once
// Mirror symmetry of a point set (a template's vertices): the plane that maps the shape onto
// itself, found or checked.
#include <optional>

#include "demea/geometry/mesh.hpp"

namespace demea {

// The plane n . x = offset, |n| = 1.
struct MirrorPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  double offset = 0.0;

  Eigen::Vector3d reflect(const Eigen::Vector3d& p) const { return p - 2.0 * (normal.dot(p) - offset) * normal; }
  // A displacement mirrored: the reflection's linear part.
  Eigen::Vector3d reflect_direction(const Eigen::Vector3d& d) const { return d - 2.0 * normal.dot(d) * normal; }
};

// The plane with normal along a coordinate axis (0 x, 1 y, 2 z) through the centre of the points'
// bounding box: the symmetry plane an artist names ("mirror in X"). Throws demea::Error for an
// axis outside 0..2 or no points.
MirrorPlane axis_mirror_plane(const Vertices& points, int axis);

// Mean distance from each reflected point to the nearest point of the set, relative to the set's
// bounding-box diagonal: 0 for an exact mirror image (at most 4000 evenly spaced points are
// reflected, so large meshes cost the same).
double mirror_error(const Vertices& points, const MirrorPlane& plane);

struct DetectedMirror {
  MirrorPlane plane;
  double error = 0.0;  // mirror_error of the plane
};

// Default tolerance of detect_mirror_plane, 1% of the diagonal. Measured on files nobody here
// made (tests/unit/core_symmetry_test): assimp-testmodels' Wuson 5e-6 (modelled symmetric),
// BCN_Epileptic.X 0.0070 (a symmetric character, slightly posed), spider.obj 0.014 (its legs are
// not mirror images), the shipped left hand 0.032.
constexpr double kMirrorTolerance = 0.01;

// The best mirror plane of the points, or nothing if none has mirror_error <= tolerance.
// Candidates: planes through the centroid normal to the three coordinate axes and to the three
// principal axes, each refined by a few rounds that re-fit the plane to the pairs (point, nearest
// point to its reflection) (a mirror ICP). Deterministic.
std::optional<DetectedMirror> detect_mirror_plane(const Vertices& points, double tolerance = kMirrorTolerance);

}  // namespace demea
