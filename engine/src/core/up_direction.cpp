#include "demea/up_direction.hpp"

#include <cctype>

#include "demea/error.hpp"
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

UpDirection detect_up_direction(const Vertices& rest) {
  if (rest.rows() == 0) throw Error("detect_up_direction: no vertices");
  Eigen::RowVector3d extent = rest.colwise().maxCoeff() - rest.colwise().minCoeff();
  if (const auto mirror = detect_mirror_plane(rest)) {
    Eigen::Index lateral = 0;
    mirror->plane.normal.cwiseAbs().maxCoeff(&lateral);
    extent(lateral) = -1;
  }
  Eigen::Index up = 1;
  extent.maxCoeff(&up);
  return {int(up), 1};
}

}  // namespace demea
