#include "demea/core/up_direction.hpp"

#include <cctype>
#include <cmath>

#include "demea/core/error.hpp"
#include "demea/geometry/mirror_plane.hpp"

namespace demea {

std::string to_string(UpDirection up) {
  return std::string(up.sign < 0 ? "-" : "+") + static_cast<char>('X' + up.axis);
}

UpDirection up_direction_from_string(const std::string& text) {
  std::string axis = text;
  int sign = 1;
  if (!axis.empty() && (axis[0] == '+' || axis[0] == '-')) {
    sign = axis[0] == '-' ? -1 : 1;
    axis = axis.substr(1);
  }
  const char letter = axis.size() == 1 ? static_cast<char>(std::toupper(static_cast<unsigned char>(axis[0]))) : '?';
  if (letter < 'X' || letter > 'Z') throw Error("up axis must be one of +X, -X, +Y, -Y, +Z, -Z, not '" + text + "'");
  return {letter - 'X', sign};
}

namespace {

// The coordinate axis closest to the normal of the points' mirror plane (left-right), -1 if none.
int lateral_axis(const Vertices& points) {
  const auto mirror = detect_mirror_plane(points);
  if (!mirror) return -1;
  Eigen::Index lateral = 0;
  mirror->plane.normal.cwiseAbs().maxCoeff(&lateral);
  return int(lateral);
}

UpDirection facing(int axis) { return {axis, axis == 1 ? -1 : 1}; }

}  // namespace

UpDirection detect_up_direction(const Vertices& rest) {
  if (rest.rows() == 0) throw Error("detect_up_direction: no vertices");
  const Eigen::RowVector3d low = rest.colwise().minCoeff();
  Eigen::RowVector3d extent = rest.colwise().maxCoeff() - low;
  const int lateral = lateral_axis(rest);
  if (lateral >= 0) extent(lateral) = -1;
  // Stands on its origin: the lowest point within 5% of the extent from zero along the axis.
  const auto grounded = [&](int axis) { return extent(axis) > 0 && std::abs(low(axis)) <= 0.05 * extent(axis); };
  int grounded_axis = -1, grounded_count = 0;
  for (int axis = 0; axis < 3; ++axis)
    if (grounded(axis)) grounded_axis = axis, ++grounded_count;
  if (grounded_count == 1) return {grounded_axis, 1};
  Eigen::Index up = 1;
  extent.maxCoeff(&up);
  return {int(up), 1};
}

UpDirection detect_front_direction(const Vertices& rest, UpDirection up) {
  if (rest.rows() == 0) throw Error("detect_front_direction: no vertices");
  const int lateral = lateral_axis(rest);
  if (lateral < 0 || lateral == up.axis) return up.axis == 2 ? UpDirection{1, -1} : UpDirection{2, 1};
  return facing(3 - up.axis - lateral);
}

}  // namespace demea
